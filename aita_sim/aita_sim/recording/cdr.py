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


class Serializer:
    """CDR bytes of the recorded message types (one typestore and its generated code, made once)."""

    def __init__(self) -> None:
        store = _store()
        self._serialize = store.serialize_cdr
        types = store.types
        self._time = types["builtin_interfaces/msg/Time"]
        self._clock = types["rosgraph_msgs/msg/Clock"]
        self._demand_supply = types["aita_msgs/msg/DemandSupply"]
        self._radio_stats = types["aita_msgs/msg/RadioStats"]
        self._status = types["aita_msgs/msg/RobotStatus"]
        self._pose = types["geometry_msgs/msg/Pose2D"]
        self._snapshot = types["aita_msgs/msg/WorldSnapshot"]

    def _stamp(self, step: int, dt: float) -> Any:
        sec, nanosec = divmod(stamp_ns(step, dt), 1_000_000_000)
        return self._time(sec=sec, nanosec=nanosec)

    def clock(self, step: int, dt: float) -> bytes:
        """/clock at a step."""
        return bytes(self._serialize(self._clock(clock=self._stamp(step, dt)), "rosgraph_msgs/msg/Clock"))

    def demand_supply(self, step: int, dt: float, demand: np.ndarray, supply: np.ndarray, processed: int) -> bytes:
        """True (or the nest's) demand and supply at a step."""
        msg = self._demand_supply(step, _NO_SEAL, self._stamp(step, dt), np.asarray(demand, np.float64),
                                  np.asarray(supply, np.uint16), int(processed))
        return bytes(self._serialize(msg, "aita_msgs/msg/DemandSupply"))

    def radio_stats(self, step: int, counts: RadioCounts) -> bytes:
        """The radio's counters of one step."""
        msg = self._radio_stats(step, _NO_SEAL, counts.sent, counts.lost, counts.out_of_range,
                                counts.dropped_capacity, counts.delivered)
        return bytes(self._serialize(msg, "aita_msgs/msg/RadioStats"))

    def snapshot(self, world: WorldState, dt: float) -> tuple[Any, bytes]:
        """The world's WorldSnapshot now (as :func:`aita_sim.recording.messages.snapshot`
        builds it) and its bytes; the message serves the viewers' topics built from it."""
        msg = self._snapshot(
            step=world.step, seal=_NO_SEAL, stamp=self._stamp(world.step, dt),
            robot_x=world.pos[:, 0].astype(np.float32), robot_y=world.pos[:, 1].astype(np.float32),
            robot_theta=world.heading.astype(np.float32), robot_task=world.task.astype(np.int8),
            robot_state=world.state.astype(np.uint8), robot_carrying=world.carrying >= 0,
            robot_active=world.active & ~world.failed, robot_distance=world.distance.astype(np.float32),
            robot_activity_changes=world.activity_changes.astype(np.uint32),
            robot_task_changes=world.task_changes.astype(np.uint32), resource_x=world.res_pos[:, 0].astype(np.float32),
            resource_y=world.res_pos[:, 1].astype(np.float32), resource_stage=world.res_stage.astype(np.uint8))
        return msg, bytes(self._serialize(msg, "aita_msgs/msg/WorldSnapshot"))

    def statuses(self, rows: StatusTable, step: int) -> list[tuple[int, bytes]]:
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
        known_work = rows.known_work.astype(np.uint32)
        known_heard = rows.known_heard_step.astype(np.uint32)
        out = []
        for row in range(len(rows)):
            lo, hi = offsets[row], offsets[row + 1]
            x, y, theta = pose[row]
            msg = self._status(step=step, robot_id=ids[row], live=live[row], task=task[row], state=state[row],
                               go_home=go_home[row], pose=self._pose(x=x, y=y, theta=theta), carrying=carrying[row],
                               work_done=work[row], demand_belief=belief[row], allocator_data=data[row],
                               known_ids=known_ids[lo:hi], known_tasks=known_tasks[lo:hi],
                               known_states=known_states[lo:hi], known_work=known_work[lo:hi].reshape(-1),
                               known_heard_step=known_heard[lo:hi])
            out.append((ids[row], bytes(self._serialize(msg, "aita_msgs/msg/RobotStatus"))))
        return out
