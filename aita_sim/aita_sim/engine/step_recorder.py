"""What the in-process engine records each step: the per-step messages, the statuses and the
snapshots serialised by :mod:`aita_sim.recording.cdr`, the viewers' topics through the ROS
message classes."""
from __future__ import annotations

from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
from rclpy.serialization import serialize_message

from aita_allocators import graph as topics
from aita_allocators.algorithms import uses_nest
from aita_allocators.core.interface import Decision, Packets
from aita_allocators.ros import status_rows
from aita_sim.config import Experiment
from aita_sim.radio import RadioCounts
from aita_sim.recording import messages
from aita_sim.recording.bag import BagWriter
from aita_sim.recording.cdr import Serializer
from aita_sim.ros import viewers
from aita_sim.world.arena import Arena
from aita_sim.world.model import World


class StepRecorder:
    """Writes demand/supply, radio counts and /clock every step, statuses and snapshots at
    their decimation, into a rosbag2 MCAP folder.

    Each step's values are kept (copies) and serialised and written ``record.batch_steps``
    steps at a time, in the order they came: the serialisers' Python stays warm in a tight loop
    instead of being evicted by the simulation's kernels between two steps (measured: a
    recorded step about 8 % faster). The bag holds the same messages as writing each at once."""

    def __init__(self, path: Path, exp: Experiment) -> None:
        self.exp = exp
        self.dt = exp.run.dt
        self.uses_nest = uses_nest(exp.run.allocator)
        self.bag = BagWriter(path, topics.recorded_topics(exp.run.robots, self.uses_nest))
        self.scene = viewers.Scene(exp.world.robot.radius, Arena.from_params(exp.world.arena))
        self.cdr = Serializer()
        self._pending: list[Callable[[], None]] = []
        self._steps_pending = 0

    def __enter__(self) -> StepRecorder:
        self.bag.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        try:
            self.flush()
        finally:
            self.bag.__exit__(*exc)

    def flush(self) -> None:
        """Serialise and write everything kept so far."""
        pending, self._pending, self._steps_pending = self._pending, [], 0
        for write in pending:
            write()

    def world(self, world: World, demand: np.ndarray, force_snapshot: bool = False) -> None:
        """The world's side of a step: clock, true demand and supply, maybe a snapshot."""
        if self._steps_pending >= self.exp.record.batch_steps:
            self.flush()
        self._steps_pending += 1
        step = world.state.step
        # ``demand`` and the supply are new arrays each step: kept as they are.
        self._pending.append(partial(self._per_step, step, demand, world.supply(), world.processed()))
        if force_snapshot or step % self.exp.record.snapshot_every == 0:
            self._pending.append(partial(self._snapshot, *self.cdr.snapshot(world.state, self.dt)))

    def _per_step(self, step: int, demand: np.ndarray, supply: np.ndarray, processed: int) -> None:
        stamp = messages.stamp_ns(step, self.dt)
        self.bag.write(topics.CLOCK, stamp, self.cdr.clock(step, self.dt))
        self.bag.write(topics.DEMAND_SUPPLY, stamp, self.cdr.demand_supply(step, self.dt, demand, supply, processed))

    def _snapshot(self, snapshot: Any, data: bytes) -> None:
        stamp = messages.stamp_ns(int(snapshot.step), self.dt)
        self.bag.write(topics.SNAPSHOT, stamp, data)
        # As the ROS recorder does: the viewers' poses and markers, built from the snapshot.
        for topic, msg in zip((topics.POSES, topics.MARKERS, topics.RESOURCES),
                              viewers.from_snapshot(snapshot, self.dt, self.scene)):
            self.bag.write(topic, stamp, serialize_message(msg))

    def radio(self, step: int, counts: RadioCounts) -> None:
        """The radio's counts of a step."""
        self._pending.append(partial(self._radio, step, counts))

    def _radio(self, step: int, counts: RadioCounts) -> None:
        self.bag.write(topics.RADIO_STATS, messages.stamp_ns(step, self.dt), self.cdr.radio_stats(step, counts))

    def statuses(self, step: int, world: World, packets: Packets, decision: Decision, talking: np.ndarray) -> None:
        """Every talking robot's broadcast, at the status decimation."""
        if step % self.exp.record.status_every:
            return
        s = world.state
        robots = np.flatnonzero(talking)
        # The same rows the ROS robot processes send, one RobotStatus each, as the ROS recorder writes them.
        rows = status_rows.table(robots, np.ones(robots.shape[0], bool), decision.rows(robots),
                                 packets.rows_at(robots) if len(packets) else packets,
                                 np.stack([s.pos[robots, 0], s.pos[robots, 1], s.heading[robots]], axis=1),
                                 s.carrying[robots] >= 0, s.work[robots])
        self._pending.append(partial(self._statuses, step, rows))

    def _statuses(self, step: int, rows: status_rows.StatusTable) -> None:
        stamp = messages.stamp_ns(step, self.dt)
        for robot, data in self.cdr.statuses(rows, step):
            self.bag.write(topics.status_topic(robot), stamp, data)

    def nest(self, step: int, demand: np.ndarray, supply: np.ndarray) -> None:
        """The nest's view (CAITA), at the status decimation."""
        if step % self.exp.record.status_every == 0:
            self._pending.append(partial(self._nest, step, np.array(demand, np.float64), np.array(supply)))

    def _nest(self, step: int, demand: np.ndarray, supply: np.ndarray) -> None:
        self.bag.write(topics.NEST_VIEW, messages.stamp_ns(step, self.dt),
                       self.cdr.demand_supply(step, self.dt, demand, supply, 0))
