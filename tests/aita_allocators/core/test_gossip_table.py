"""DAITA memory: merging keeps fresher entries and never counts work twice."""
from __future__ import annotations

import numpy as np

from aita_allocators.core.demand import DemandParams
from aita_allocators.core.gossip_table import GossipTable
from aita_allocators.core.interface import Inbox
from aita_allocators.core.vocabulary import State

DEMAND = DemandParams(initial=(10.0, 0.0, 0.0), increase=0.0, period=500)


def sender_table(roster: int, sender: int, step: int, task: int, work: tuple[int, int, int]) -> GossipTable:
    m = GossipTable.initial(np.array([sender]), roster)
    m.note_self(step, np.array([task], np.int8), np.array([State.CORE_WORKER], np.int8), np.array([work], np.uint32))
    return m


def test_hearing_the_same_news_twice_counts_work_once() -> None:
    me = GossipTable.initial(np.array([0]), 3)
    packet = sender_table(3, 1, step=5, task=0, work=(4, 0, 0)).packets()
    for _ in range(3):
        me.merge(Inbox(packet=np.array([0]), packets=packet))
    assert me.demand(6, DEMAND)[0, 0] == 10 - 4
    assert me.demand(6, DEMAND)[0, 1] == 4  # four dumped resources wait for nest processing


def test_an_older_packet_arriving_late_changes_nothing() -> None:
    me = GossipTable.initial(np.array([0]), 3)
    new = sender_table(3, 1, step=9, task=2, work=(4, 1, 1)).packets()
    old = sender_table(3, 1, step=3, task=0, work=(2, 0, 0)).packets()
    me.merge(Inbox(packet=np.array([0]), packets=new))
    me.merge(Inbox(packet=np.array([0]), packets=old))
    assert me.task[0, 1] == 2 and me.heard[0, 1] == 9
    assert list(me.work[0, 1]) == [4, 1, 1]


def test_gossip_spreads_second_hand_news_with_its_original_time() -> None:
    roster = 3
    a = sender_table(roster, 2, step=4, task=1, work=(0, 3, 0))
    b = GossipTable.initial(np.array([1]), roster)
    b.merge(Inbox(packet=np.array([0]), packets=a.packets()))
    me = GossipTable.initial(np.array([0]), roster)
    me.merge(Inbox(packet=np.array([0]), packets=b.packets()))
    assert me.heard[0, 2] == 4 and me.task[0, 2] == 1  # robot 2, heard of through robot 1


def test_silent_robots_stop_counting_as_supply_after_gone_after() -> None:
    me = GossipTable.initial(np.array([0]), 2)
    me.merge(Inbox(packet=np.array([0]), packets=sender_table(2, 1, step=10, task=0, work=(0, 0, 0)).packets()))
    assert me.supply(step=10 + 100, gone_after=100)[0, 0] == 1
    assert me.supply(step=10 + 101, gone_after=100)[0, 0] == 0
    # ... and count again when heard of again (a robot that rejoins).
    me.merge(Inbox(packet=np.array([0]), packets=sender_table(2, 1, step=300, task=0, work=(0, 0, 0)).packets()))
    assert me.supply(step=301, gone_after=100)[0, 0] == 1


def test_merging_from_views_of_the_same_memory_is_order_safe() -> None:
    # In-process, every robot's table lives in one GossipTable and packets are views of it.
    roster = 4
    shared = GossipTable.initial(np.arange(roster), roster)
    shared.note_self(1, np.array([0, 1, 2, 0], np.int8), np.full(roster, State.CORE_WORKER, np.int8),
                     np.eye(roster, 3, dtype=np.uint32))
    copy = shared.copy()
    ring = np.array([1, 2, 3, 0])
    shared.merge(Inbox(packet=ring, packets=shared.packets()))
    copy.merge(Inbox(packet=ring, packets=copy.copy().packets()))
    for name in ("task", "state", "work", "heard"):
        np.testing.assert_array_equal(getattr(shared, name), getattr(copy, name))


def test_the_believed_demand_is_demand_from_work_of_the_summed_table() -> None:
    from aita_allocators.core.demand import DemandParams, demand_from_work

    rng = np.random.default_rng(2)
    params = DemandParams(initial=(23.5, 0.0, 1.0), increase=0.7, period=13)
    for _ in range(50):
        table = GossipTable.initial(np.arange(4), 30)
        table.work[:] = rng.integers(0, 5000, table.work.shape)
        step = int(rng.integers(0, 100_000))
        expected = demand_from_work(params, step, table.work.sum(axis=1, dtype=np.int64))
        np.testing.assert_array_equal(table.demand(step, params), expected)


def test_a_refresh_is_a_merge_then_a_self_note_then_the_demand() -> None:
    """The one compiled call every gossip step begins with equals its three parts, packets
    that are views of the very tables included."""
    rng = np.random.default_rng(8)
    params = DemandParams(initial=(30.0, 2.0, 0.0), increase=1.5, period=7)
    roster = 12
    for step in range(1, 60):
        ids = rng.choice(roster, int(rng.integers(1, roster)), replace=False)
        table = GossipTable.initial(ids, roster)
        table.task[:] = rng.integers(-1, 3, table.task.shape)
        table.state[:] = rng.integers(0, 5, table.state.shape)
        table.work[:] = rng.integers(0, 50, table.work.shape)
        table.heard[:] = rng.integers(-1, step, table.heard.shape)
        packet = np.where(rng.random(ids.shape[0]) < 0.7, rng.integers(0, ids.shape[0], ids.shape[0]), -1)
        task, state = rng.integers(-1, 3, ids.shape[0]), rng.integers(0, 5, ids.shape[0])
        work = rng.integers(0, 80, (ids.shape[0], 3))
        parts = table.copy()
        parts.merge(Inbox(packet=packet, packets=parts.packets()))
        parts.note_self(step, task, state, work)
        demand = table.refresh(Inbox(packet=packet, packets=table.packets()), step, task, state, work, params)
        np.testing.assert_array_equal(demand, parts.demand(step, params))
        for name in ("task", "state", "work", "heard"):
            np.testing.assert_array_equal(getattr(table, name), getattr(parts, name), err_msg=name)
