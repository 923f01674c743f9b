"""The bag's per-step messages serialised straight from arrays, by rosbags' CDR serializer
from the bag's own type definitions (:func:`aita_sim.recording.bag.typestore`).

Both recorders write these: /clock and demand/supply every step, the radio's counts, and
each robot's RobotStatus at the status decimation; the in-process recorder its snapshots too
(rclpy took ~0.8 ms a snapshot, these ~40 us). Going through rclpy's message classes
cost 20-50 us a small message and ~140 us a status (the generated setters and the C
conversion); the typestore's dataclasses take numpy arrays as they are. Seals are zero, as
the ROS recorder writes them. The live node set still publishes rclpy messages
(:mod:`aita_sim.recording.messages`); a test checks that both spell the same messages.
"""
from __future__ import annotations

from collections.abc import Iterable, Iterator, Sequence
from functools import lru_cache
from typing import Any

import numpy as np

from aita_allocators.ros.status_rows import StatusTable
from aita_sim.radio import RadioCounts
from aita_sim.recording.bag import typestore
from aita_sim.recording.messages import stamp_ns
from aita_sim.world.model import WorldState

_NO_SEAL = np.zeros(32, np.uint8)


@lru_cache(maxsize=1)
def _store() -> Any:
    return typestore()


# CDR's encapsulation header, little endian (rosbags writes [0, 1] and two zero option bytes).
_HEADER = b"\x00\x01\x00\x00"
_BUFFER_BYTES = 1 << 16


class Serializer:
    """CDR bytes of the recorded message types (one typestore and its generated code, made once).

    The batched methods run rosbags' generated serializer of each message type on one reused
    message object per type, into shared buffers: the bytes :meth:`rosbags.typesys.store.Typestore.
    serialize_cdr` makes (a test compares), without a new dataclass, a buffer, a size pass and
    a copy per message, which cost as much again as the serializer itself."""

    def __init__(self) -> None:
        store = _store()
        self._store = store
        types = store.types
        self._time = types["builtin_interfaces/msg/Time"]
        self._clock = types["rosgraph_msgs/msg/Clock"]
        self._demand_supply = types["aita_msgs/msg/DemandSupply"]
        self._radio_stats = types["aita_msgs/msg/RadioStats"]
        self._status = types["aita_msgs/msg/RobotStatus"]
        self._pose = types["geometry_msgs/msg/Pose2D"]
        self._snapshot = types["aita_msgs/msg/WorldSnapshot"]

    def _each(self, typename: str, messages: Iterable[Any], buffer_bytes: int = _BUFFER_BYTES) -> list[memoryview]:
        """Every message (a reused object may come again, changed) as its CDR bytes, views of
        buffers of at least ``buffer_bytes`` shared by many messages (0: one message, a buffer
        of its own size)."""
        store = self._store
        msgdef = store.get_msgdef(typename)
        getsize, serialize = msgdef.getsize_cdr, msgdef.serialize_cdr_le
        out = []
        buffer, pos, capacity = memoryview(bytearray(0)), 4, 0
        for msg in messages:
            size = 4 + getsize(0, msg, store)
            # Each message starts 4 bytes before a multiple of 8, so its body (after the
            # header) is aligned in the buffer as rosbags aligns it from the body's own start.
            start = (pos + 4 + 7) & -8
            if start - 4 + size > capacity:
                capacity = max(buffer_bytes, size + 8)
                buffer, start = memoryview(bytearray(capacity)), 8
            buffer[start - 4:start] = _HEADER
            end = serialize(buffer, start, msg, store)
            if end - start + 4 != size:
                raise AssertionError(f"{typename}: serialised {end - start + 4} bytes, sized {size}")
            out.append(buffer[start - 4:end])
            pos = end
        return out

    def clocks(self, steps: Sequence[int], dt: float, buffer_bytes: int = _BUFFER_BYTES) -> list[memoryview]:
        """/clock at each step."""
        time = self._time(sec=0, nanosec=0)
        msg = self._clock(clock=time)

        def fill() -> Iterator[Any]:
            for step in steps:
                time.sec, time.nanosec = divmod(stamp_ns(step, dt), 1_000_000_000)
                yield msg
        return self._each("rosgraph_msgs/msg/Clock", fill(), buffer_bytes)

    def demand_supplies(self, rows: Sequence[tuple[int, np.ndarray, np.ndarray, int]], dt: float,
                        buffer_bytes: int = _BUFFER_BYTES) -> list[memoryview]:
        """True (or the nest's) demand and supply, each row (step, demand, supply, processed)."""
        time = self._time(sec=0, nanosec=0)
        msg = self._demand_supply(0, _NO_SEAL, time, None, None, 0)

        def fill() -> Iterator[Any]:
            for step, demand, supply, processed in rows:
                msg.step = step
                time.sec, time.nanosec = divmod(stamp_ns(step, dt), 1_000_000_000)
                msg.demand, msg.supply = np.asarray(demand, np.float64), np.asarray(supply, np.uint16)
                msg.processed = int(processed)
                yield msg
        return self._each("aita_msgs/msg/DemandSupply", fill(), buffer_bytes)

    def radio_stats_of(self, rows: Sequence[tuple[int, RadioCounts]],
                       buffer_bytes: int = _BUFFER_BYTES) -> list[memoryview]:
        """The radio's counters, each row (step, counts)."""
        msg = self._radio_stats(0, _NO_SEAL, 0, 0, 0, 0, 0)

        def fill() -> Iterator[Any]:
            for step, counts in rows:
                msg.step = step
                msg.sent, msg.lost, msg.out_of_range = counts.sent, counts.lost, counts.out_of_range
                msg.dropped_capacity, msg.delivered = counts.dropped_capacity, counts.delivered
                yield msg
        return self._each("aita_msgs/msg/RadioStats", fill(), buffer_bytes)

    def clock(self, step: int, dt: float) -> bytes:
        """/clock at a step."""
        return bytes(self.clocks([step], dt, 0)[0])

    def demand_supply(self, step: int, dt: float, demand: np.ndarray, supply: np.ndarray, processed: int) -> bytes:
        """True (or the nest's) demand and supply at a step."""
        return bytes(self.demand_supplies([(step, demand, supply, processed)], dt, 0)[0])

    def radio_stats(self, step: int, counts: RadioCounts) -> bytes:
        """The radio's counters of one step."""
        return bytes(self.radio_stats_of([(step, counts)], 0)[0])

    def snapshot(self, world: WorldState, dt: float) -> tuple[Any, bytes]:
        """The world's WorldSnapshot now (as :func:`aita_sim.recording.messages.snapshot`
        builds it) and its bytes; the message serves the viewers' topics built from it."""
        sec, nanosec = divmod(stamp_ns(world.step, dt), 1_000_000_000)
        msg = self._snapshot(
            step=world.step, seal=_NO_SEAL, stamp=self._time(sec=sec, nanosec=nanosec),
            robot_x=world.pos[:, 0].astype(np.float32), robot_y=world.pos[:, 1].astype(np.float32),
            robot_theta=world.heading.astype(np.float32), robot_task=world.task.astype(np.int8),
            robot_state=world.state.astype(np.uint8), robot_carrying=world.carrying >= 0,
            robot_active=world.active & ~world.failed, robot_distance=world.distance.astype(np.float32),
            robot_activity_changes=world.activity_changes.astype(np.uint32),
            robot_task_changes=world.task_changes.astype(np.uint32), resource_x=world.res_pos[:, 0].astype(np.float32),
            resource_y=world.res_pos[:, 1].astype(np.float32), resource_stage=world.res_stage.astype(np.uint8))
        return msg, bytes(self._store.serialize_cdr(msg, "aita_msgs/msg/WorldSnapshot"))

    def statuses(self, rows: StatusTable, step: int) -> list[tuple[int, memoryview]]:
        """Every row as its robot's RobotStatus of ``step``: (robot, CDR bytes)."""
        offsets = rows.offsets.tolist()
        ids, live, task, state = (rows.robot_id.tolist(), rows.live.tolist(), rows.task.tolist(),
                                  rows.state.tolist())
        go_home, carrying, pose = rows.go_home.tolist(), rows.carrying.tolist(), rows.pose.tolist()
        work = rows.work_done.astype(np.uint32)
        belief = rows.demand_belief.astype(np.float64)
        data = rows.allocator_data.astype(np.float64)
        known_ids = rows.known_ids.astype(np.uint16)
        known_tasks = rows.known_tasks.astype(np.int8)
        known_states = rows.known_states.astype(np.uint8)
        known_work = rows.known_work.astype(np.uint32).reshape(-1)
        known_heard = rows.known_heard_step.astype(np.uint32)
        where = self._pose(x=0.0, y=0.0, theta=0.0)
        msg = self._status(step, 0, False, 0, 0, False, where, False, None, None, None, None, None, None, None, None)

        def fill() -> Iterator[Any]:
            for row in range(len(ids)):
                lo, hi = offsets[row], offsets[row + 1]
                where.x, where.y, where.theta = pose[row]
                msg.robot_id, msg.live, msg.task, msg.state = ids[row], live[row], task[row], state[row]
                msg.go_home, msg.carrying = go_home[row], carrying[row]
                msg.work_done, msg.demand_belief, msg.allocator_data = work[row], belief[row], data[row]
                msg.known_ids, msg.known_tasks = known_ids[lo:hi], known_tasks[lo:hi]
                msg.known_states = known_states[lo:hi]
                msg.known_work, msg.known_heard_step = known_work[3 * lo:3 * hi], known_heard[lo:hi]
                yield msg
        return list(zip(ids, self._each("aita_msgs/msg/RobotStatus", fill())))
