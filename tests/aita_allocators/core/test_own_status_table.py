"""The own-status table keeps its sums as it goes; whatever the packets, it must believe what the
whole-roster table believes of the same news: the same tables, demand and supply, every step."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from aita_allocators.core.demand import DemandParams
from aita_allocators.core.gossip_table import GossipTable
from aita_allocators.core.interface import Inbox, OwnStatus
from aita_allocators.core.own_status_table import OwnStatusTable, new_table
from aita_allocators.core.vocabulary import N_TASKS, NO_TASK, State

DEMAND = DemandParams(initial=(30.0, 0.0, 0.0), increase=2.0, period=7)


def random_statuses(rng: np.random.Generator, roster: int, senders: int, step: int, work: np.ndarray) -> OwnStatus:
    """Some robots' own entries: any task and state, work that only grows, noted up to a few
    steps ago (or earlier than what the receiver already knows: late news)."""
    who = rng.choice(roster, size=senders, replace=False)
    work[who] += rng.integers(0, 3, size=(senders, N_TASKS)).astype(np.uint32)
    return OwnStatus(sender=who.astype(np.int64), task=rng.integers(NO_TASK, N_TASKS, senders).astype(np.int8),
                     state=rng.integers(0, int(State.CORE_WORKER) + 1, senders).astype(np.int8),
                     work=work[who].copy(), heard=np.maximum(step - rng.integers(1, 6, senders), 0).astype(np.int64),
                     data=np.zeros((senders, 0)))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), roster=st.integers(2, 12), gone_after=st.integers(0, 12),
       jumps=st.integers(1, 3))
def test_the_own_status_table_believes_what_the_whole_table_does(seed: int, roster: int, gone_after: int,
                                                                 jumps: int) -> None:
    rng = np.random.default_rng(seed)
    ids = np.arange(roster)
    own = new_table(ids, roster, "own_status", gone_after)
    whole = new_table(ids, roster, "table", gone_after)
    assert isinstance(own, OwnStatusTable) and type(whole) is GossipTable
    work = np.zeros((roster, N_TASKS), np.uint32)
    step = 0
    for _ in range(60):
        step += int(rng.integers(1, jumps + 1))  # a robot node that was late skips steps
        said = random_statuses(rng, roster, int(rng.integers(1, roster + 1)), step, work)
        packet = rng.integers(-1, len(said), roster)
        packet[said.sender[np.maximum(packet, 0)] == ids] = -1  # nobody hears itself
        task = rng.integers(NO_TASK, N_TASKS, roster).astype(np.int8)
        state = rng.integers(0, int(State.CORE_WORKER) + 1, roster).astype(np.int8)
        work[ids] += rng.integers(0, 2, size=(roster, N_TASKS)).astype(np.uint32)
        a = own.refresh(Inbox(packet, said), step, task, state, work, DEMAND)
        b = whole.refresh(Inbox(packet, said.tables(roster)), step, task, state, work, DEMAND)
        assert np.array_equal(a, b)
        for name in ("task", "state", "work", "heard"):
            assert np.array_equal(getattr(own, name), getattr(whole, name)), name
        assert np.array_equal(own.supply(step, gone_after), whole.supply(step, gone_after))
        later = step + int(rng.integers(0, 3))  # supply asked a little later, as beliefs are
        assert np.array_equal(own.supply(later, gone_after), whole.supply(later, gone_after))
        # The second noting of a step (after the round) changes the own entry only.
        task = rng.integers(NO_TASK, N_TASKS, roster).astype(np.int8)
        state = rng.integers(0, int(State.CORE_WORKER) + 1, roster).astype(np.int8)
        own.note_self(step, task, state, work)
        whole.note_self(step, task, state, work)
        assert np.array_equal(own.demand(step, DEMAND), whole.demand(step, DEMAND))
    assert np.array_equal(own.counted(step, gone_after), whole.counted(step, gone_after))


def test_the_packets_are_each_robots_own_entry_and_the_tables_they_stand_for() -> None:
    ids = np.array([2, 0])
    table = OwnStatusTable.initial_own(ids, 4, gone_after=10)
    table.note_self(5, np.array([1, 2], np.int8), np.array([State.CORE_WORKER, State.RESTING], np.int8),
                    np.array([[1, 2, 3], [4, 5, 6]], np.uint32))
    packets = table.packets()
    assert packets.sender.tolist() == [2, 0] and packets.task.tolist() == [1, 2]
    assert packets.heard.tolist() == [5, 5] and packets.work.tolist() == [[1, 2, 3], [4, 5, 6]]
    whole = packets.tables(4)
    assert whole.heard.tolist() == [[-1, -1, 5, -1], [5, -1, -1, -1]]
    assert whole.work[0, 2].tolist() == [1, 2, 3] and int(whole.work.sum()) == 21
    again = OwnStatus.of(whole)
    for name in ("sender", "task", "state", "work", "heard"):
        assert np.array_equal(getattr(again, name), getattr(packets, name))


def test_a_ring_too_short_for_gone_after_falls_back_to_the_pass_and_stays_exact() -> None:
    """A gone_after longer than the ring can hold: rows counted by a pass, the same numbers."""
    roster, gone_after = 3, 100
    own = OwnStatusTable.initial_own(np.arange(roster), roster, gone_after)
    own.ring = own.ring[:4].copy()  # as a ring capped by memory would be
    whole = GossipTable.initial(np.arange(roster), roster)
    work = np.zeros((roster, N_TASKS), np.uint32)
    for step in range(1, 40):
        said = OwnStatus(sender=np.array([(step % 2) + 1]), task=np.array([0], np.int8),
                         state=np.array([State.CORE_WORKER], np.int8), work=np.array([[step, 0, 0]], np.uint32),
                         heard=np.array([step - 1]), data=np.zeros((1, 0)))
        packet = np.array([0, -1, -1])
        rest = np.full(roster, State.RESTING, np.int8)
        own.refresh(Inbox(packet, said), step, np.zeros(roster, np.int8), rest, work, DEMAND)
        whole.refresh(Inbox(packet, said.tables(roster)), step, np.zeros(roster, np.int8), rest, work, DEMAND)
        assert np.array_equal(own.supply(step, gone_after), whole.supply(step, gone_after))
    assert own.by_pass[0]


def test_a_run_of_own_status_news_never_needs_the_pass(monkeypatch) -> None:
    """News as a run brings it (each packet noted the step before, one per robot per step):
    supply always comes from the sums, never from a pass over the roster, and is right."""
    from aita_allocators.core import gossip_table, own_status_table

    def no_pass(*args, **kwargs):
        raise AssertionError("a pass over the roster")

    monkeypatch.setattr(own_status_table, "_supply", no_pass)
    monkeypatch.setattr(GossipTable, "supply", no_pass)
    roster, gone_after = 30, 25
    rng = np.random.default_rng(5)
    ids = np.arange(roster)
    own = OwnStatusTable.initial_own(ids, roster, gone_after)
    whole = GossipTable.initial(ids, roster)
    work = np.zeros((roster, N_TASKS), np.uint32)
    said = own.packets()
    for step in range(200):
        packet = rng.integers(-1, roster, roster)
        packet[packet == ids] = -1
        packet[rng.random(roster) < 0.3] = -1  # a third hear nothing (silence: entries expire)
        task = rng.integers(NO_TASK, N_TASKS, roster).astype(np.int8)
        state = rng.integers(0, int(State.CORE_WORKER) + 1, roster).astype(np.int8)
        own.refresh(Inbox(packet, said), step, task, state, work, DEMAND)
        whole.refresh(Inbox(packet, said.tables(roster)), step, task, state, work, DEMAND)
        expected = gossip_table._supply(whole.task, whole.state, whole.heard, step, gone_after, N_TASKS,
                                        int(State.TEMP_WORKER))
        assert np.array_equal(own.supply(step, gone_after), expected)
        said = own.packets()
    assert not own.by_pass.any()
