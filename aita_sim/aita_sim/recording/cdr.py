"""The bag's per-step messages serialised straight from arrays, in the CDR layout of the bag's
own type definitions (:func:`aita_sim.recording.bag.typestore`).

Both recorders write these: /clock and demand/supply every step, the radio's counts, and
each robot's RobotStatus at the status decimation; the in-process recorder its snapshots too.
Many messages of a type go at once through :mod:`aita_sim.recording.cdr_columns` (a status
~1-5 us, against ~30 us through rosbags' per-message serializer and ~140 us through rclpy's
message classes); the snapshot, one every few dozen steps, through rosbags' serializer
(~40 us, rclpy took ~0.8 ms). Seals are zero, as the ROS recorder writes them. The live node
set still publishes rclpy messages (:mod:`aita_sim.recording.messages`); a test checks that
both spell the same messages.
"""
from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache
from typing import Any

import numpy as np

from aita_allocators.ros.status_rows import StatusTable
from aita_sim.radio import RadioCounts
from aita_sim.recording.bag import typestore
from aita_sim.recording.cdr_columns import ColumnSerializer
from aita_sim.recording.messages import stamp_ns
from aita_sim.recording.step_batch import SnapshotValues, snapshot_values
from aita_sim.world.model import WorldState

_NO_SEAL = np.zeros(32, np.uint8)


@lru_cache(maxsize=1)
def _store() -> Any:
    return typestore()


class Serializer:
    """CDR bytes of the recorded message types (one typestore, made once).

    The per-step messages and the statuses are written many at a time from arrays by
    :class:`aita_sim.recording.cdr_columns.ColumnSerializer` (the bytes rosbags'
    ``serialize_cdr`` makes, a test compares), the snapshot by rosbags itself."""

    def __init__(self) -> None:
        store = _store()
        self.store = store  # the bag's types (also for whoever serialises beside these)
        types = store.types
        self._time = types["builtin_interfaces/msg/Time"]
        self._snapshot = types["aita_msgs/msg/WorldSnapshot"]
        self._clock = ColumnSerializer(store, "rosgraph_msgs/msg/Clock")
        self._demand_supply = ColumnSerializer(store, "aita_msgs/msg/DemandSupply")
        self._radio_stats = ColumnSerializer(store, "aita_msgs/msg/RadioStats")
        self._status = ColumnSerializer(store, "aita_msgs/msg/RobotStatus")

    def clocks(self, steps: Sequence[int], dt: float) -> list[memoryview]:
        """/clock at each step."""
        sec, nanosec = _stamps(steps, dt)
        return self._clock.serialize(len(steps), {"clock.sec": sec, "clock.nanosec": nanosec})

    def demand_supplies(self, steps: np.ndarray, demand: np.ndarray, supply: np.ndarray, processed: np.ndarray,
                           dt: float) -> list[memoryview]:
        """True (or the nest's) demand and supply of ``steps`` (demand and supply [n, 3])."""
        if not len(steps):
            return []
        step_list = steps.tolist()
        sec, nanosec = _stamps(step_list, dt)
        return self._demand_supply.serialize(len(step_list), {
            "step": steps, "seal": _NO_SEAL, "stamp.sec": sec, "stamp.nanosec": nanosec, "demand": demand,
            "supply": supply, "processed": processed})

    def radio_stats_of(self, steps: np.ndarray, counts: np.ndarray) -> list[memoryview]:
        """The radio's counters of ``steps``, ``counts`` [n, 5]: sent, lost, out of range,
        dropped for capacity, delivered."""
        if not len(steps):
            return []
        return self._radio_stats.serialize(len(steps), {
            "step": steps, "seal": _NO_SEAL, "sent": counts[:, 0], "lost": counts[:, 1],
            "out_of_range": counts[:, 2], "dropped_capacity": counts[:, 3], "delivered": counts[:, 4]})

    def clock(self, step: int, dt: float) -> bytes:
        """/clock at a step."""
        return bytes(self.clocks([step], dt)[0])

    def demand_supply(self, step: int, dt: float, demand: np.ndarray, supply: np.ndarray, processed: int) -> bytes:
        """True (or the nest's) demand and supply at a step."""
        return bytes(self.demand_supplies(np.array([step], np.int64), np.asarray(demand, np.float64).reshape(1, -1),
                                          np.asarray(supply).reshape(1, -1), np.array([processed], np.int64), dt)[0])

    def radio_stats(self, step: int, counts: RadioCounts) -> bytes:
        """The radio's counters of one step."""
        return bytes(self.radio_stats_of(np.array([step], np.int64), np.array(
            [[counts.sent, counts.lost, counts.out_of_range, counts.dropped_capacity, counts.delivered]], np.int64))[0])

    def snapshot(self, world: WorldState, dt: float) -> tuple[Any, bytes]:
        """The world's WorldSnapshot now (as :func:`aita_sim.recording.messages.snapshot`
        builds it) and its bytes."""
        return self.snapshot_of(world.step, snapshot_values(world), dt)

    def snapshot_of(self, step: int, values: SnapshotValues, dt: float) -> tuple[Any, bytes]:
        """The WorldSnapshot of ``step`` with these arrays, and its bytes; the message serves
        the viewers' topics built from it."""
        sec, nanosec = divmod(stamp_ns(step, dt), 1_000_000_000)
        msg = self._snapshot(step=step, seal=_NO_SEAL, stamp=self._time(sec=sec, nanosec=nanosec), **values)
        return msg, bytes(self.store.serialize_cdr(msg, "aita_msgs/msg/WorldSnapshot"))

    def statuses(self, rows: StatusTable, step: int | np.ndarray) -> list[tuple[int, memoryview]]:
        """Every row as its robot's RobotStatus of ``step`` (one for all, or each row's):
        (robot, CDR bytes)."""
        n = len(rows)
        count = rows.known_count
        written = self._status.serialize(n, {
            "step": step, "robot_id": rows.robot_id, "live": rows.live, "task": rows.task, "state": rows.state,
            "go_home": rows.go_home, "pose.x": rows.pose[:, 0], "pose.y": rows.pose[:, 1],
            "pose.theta": rows.pose[:, 2], "carrying": rows.carrying, "work_done": rows.work_done,
            "demand_belief": rows.demand_belief, "allocator_data": rows.allocator_data,
            "known_ids": rows.known_ids, "known_tasks": rows.known_tasks, "known_states": rows.known_states,
            "known_work": rows.known_work, "known_heard_step": rows.known_heard_step},
            {"known_ids": count, "known_tasks": count, "known_states": count, "known_work": 3 * count,
             "known_heard_step": count})
        return list(zip(rows.robot_id.tolist(), written))


def _stamps(steps: Sequence[int], dt: float) -> tuple[list[int], list[int]]:
    """The stamps' seconds and nanoseconds of steps."""
    pairs = [divmod(stamp_ns(step, dt), 1_000_000_000) for step in steps]
    return [sec for sec, _ in pairs], [nanosec for _, nanosec in pairs]
