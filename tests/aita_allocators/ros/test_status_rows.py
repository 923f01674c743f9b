"""Statuses as rows: what a batch broadcasts crosses the message and comes back unchanged."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from rclpy.serialization import deserialize_message

from aita_allocators.core.interface import Packets
from aita_allocators.ros import status_rows
from aita_msgs.msg import RobotStatuses

ROSTER = 12  # the roster of the conftest's status_batch


def same(a: status_rows.StatusTable, b: status_rows.StatusTable) -> None:
    for name in status_rows.StatusTable.__dataclass_fields__:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), robots=st.integers(0, ROSTER), width=st.integers(0, 4))
def test_rows_cross_the_wire_unchanged_and_give_back_the_broadcasts(status_batch, seed: int, robots: int,
                                                                     width: int) -> None:
    _, _, packets, rows = status_batch(seed, robots, width)
    wire = status_rows.RowsWriter(RobotStatuses).write(rows, step=100)
    back = status_rows.table_of(deserialize_message(wire, RobotStatuses).statuses)
    same(rows, back)
    same(rows, status_rows.RowsReader(RobotStatuses).read(wire)[1])
    again = status_rows.packets_of(back, ROSTER, width)
    for name in ("sender", "task", "state", "work", "heard", "data"):
        np.testing.assert_array_equal(getattr(again, name), getattr(packets, name), err_msg=name)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), robots=st.integers(1, ROSTER), picks=st.lists(st.integers(0, 100), max_size=6))
def test_taking_rows_keeps_each_rows_own_gossip(status_batch, seed: int, robots: int, picks: list[int]) -> None:
    _, _, packets, rows = status_batch(seed, robots, 1)
    index = np.array([p % robots for p in picks], np.int64)
    taken = status_rows.packets_of(status_rows.take(rows, index), ROSTER, 1)
    np.testing.assert_array_equal(taken.heard, packets.heard[index])
    np.testing.assert_array_equal(taken.work, packets.work[index])
    halves = status_rows.concat([status_rows.take(rows, np.arange(robots // 2)),
                                 status_rows.take(rows, np.arange(robots // 2, robots))])
    same(halves, rows)


def test_an_allocator_that_broadcasts_nothing_sends_rows_without_gossip(status_batch) -> None:
    ids, decision, _, _ = status_batch(1, 4, 0)
    rows = status_rows.table(ids, np.ones(4, bool), decision, Packets.empty(ROSTER), np.zeros((4, 2)),
                             np.zeros(4, bool), np.zeros((4, 3)))
    assert rows.known_count.tolist() == [0] * 4 and rows.known_ids.shape == (0,)
    assert rows.pose[:, 2].tolist() == [0.0] * 4  # no heading given: 0
    assert len(status_rows.concat([])) == 0
