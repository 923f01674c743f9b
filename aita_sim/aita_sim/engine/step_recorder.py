"""What the in-process engine records each step: the per-step messages, the statuses and the
snapshots serialised by :mod:`aita_sim.recording.cdr`, the viewers' topics through the ROS
message classes."""
from __future__ import annotations

import itertools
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
from aita_sim.world.model import Tally, World

# What a step leaves to write, in the order it came: (kind, values).
_STEP, _SNAPSHOT, _STATUSES, _NEST, _RADIO = range(5)


class StepRecorder:
    """Writes demand/supply, radio counts and /clock every step, statuses and snapshots at
    their decimation, into a rosbag2 MCAP folder.

    Each step's values are kept (copies) and serialised and written ``record.batch_steps``
    steps at a time, in the order they came: each message type's serializer runs over the
    whole batch at once (one reused message, shared buffers) and the batch's records go to the
    bag in one write, instead of per message three calls between the simulation's kernels. The
    bag holds the same messages as writing each at once (a test compares)."""

    def __init__(self, path: Path, exp: Experiment) -> None:
        self.exp = exp
        self.dt = exp.run.dt
        self.uses_nest = uses_nest(exp.run.allocator)
        self.bag = BagWriter(path, topics.recorded_topics(exp.run.robots, self.uses_nest))
        self.scene = viewers.Scene(exp.world.robot.radius, Arena.from_params(exp.world.arena))
        self.cdr = Serializer()
        self._pending: list[tuple[int, tuple[Any, ...]]] = []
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
        if not pending:
            return
        dt, cdr = self.dt, self.cdr
        of_kind: dict[int, list[Any]] = {kind: [] for kind in range(5)}
        for kind, values in pending:
            of_kind[kind].append(values)
        clocks = iter(cdr.clocks([values[0] for values in of_kind[_STEP]], dt))
        demand_supply = iter(cdr.demand_supplies(of_kind[_STEP], dt))
        nest = iter(cdr.demand_supplies(of_kind[_NEST], dt))
        radio = iter(cdr.radio_stats_of(of_kind[_RADIO]))
        # All the batch's statuses in one pass, each row with its own step.
        tables = [values[1] for values in of_kind[_STATUSES]]
        statuses = iter(cdr.statuses(status_rows.concat(tables), np.repeat(
            [values[0] for values in of_kind[_STATUSES]], [len(t) for t in tables]).astype(np.int64)))
        records: list[tuple[str, int, bytes | memoryview]] = []
        for kind, values in pending:
            stamp = messages.stamp_ns(values[0], dt)
            if kind == _STEP:
                records.append((topics.CLOCK, stamp, next(clocks)))
                records.append((topics.DEMAND_SUPPLY, stamp, next(demand_supply)))
            elif kind == _RADIO:
                records.append((topics.RADIO_STATS, stamp, next(radio)))
            elif kind == _STATUSES:
                records.extend((topics.status_topic(robot), stamp, data)
                               for robot, data in itertools.islice(statuses, len(values[1])))
            elif kind == _NEST:
                records.append((topics.NEST_VIEW, stamp, next(nest)))
            else:
                _, snapshot, data = values
                records.append((topics.SNAPSHOT, stamp, data))
                # As the ROS recorder does: the viewers' poses and markers, built from the snapshot.
                records.extend((topic, stamp, serialize_message(msg)) for topic, msg in zip(
                    (topics.POSES, topics.MARKERS, topics.RESOURCES), viewers.from_snapshot(snapshot, dt, self.scene)))
        self.bag.write_many(records)

    def world(self, world: World, demand: np.ndarray, tally: Tally, force_snapshot: bool = False) -> None:
        """The world's side of a step (``tally`` is the world's now): clock, true demand and
        supply, maybe a snapshot."""
        if self._steps_pending >= self.exp.record.batch_steps:
            self.flush()
        self._steps_pending += 1
        step = world.state.step
        # ``demand`` and the tally's supply are new arrays each step: kept as they are.
        self._pending.append((_STEP, (step, demand, tally.supply, tally.processed)))
        if force_snapshot or step % self.exp.record.snapshot_every == 0:
            self._pending.append((_SNAPSHOT, (step, *self.cdr.snapshot(world.state, self.dt))))

    def radio(self, step: int, counts: RadioCounts) -> None:
        """The radio's counts of a step."""
        self._pending.append((_RADIO, (step, counts)))

    def statuses(self, step: int, world: World, packets: Packets, decision: Decision, talking: np.ndarray) -> None:
        """Every talking robot's broadcast, at the status decimation."""
        if step % self.exp.record.status_every:
            return
        s = world.state
        robots = np.flatnonzero(talking)
        decision = decision.rows(robots)  # copies: the allocator may reuse its arrays
        if len(packets) and robots.shape[0] < talking.shape[0]:
            # When everyone talks (the usual case) the table copies what it takes of them itself.
            packets = packets.rows_at(robots)
        # The same rows the ROS robot processes send, one RobotStatus each, as the ROS recorder writes them.
        rows = status_rows.table(robots, np.ones(robots.shape[0], bool), decision, packets,
                                 np.stack([s.pos[robots, 0], s.pos[robots, 1], s.heading[robots]], axis=1),
                                 s.carrying[robots] >= 0, s.work[robots])
        self._pending.append((_STATUSES, (step, rows)))

    def nest(self, step: int, demand: np.ndarray, supply: np.ndarray) -> None:
        """The nest's view (CAITA), at the status decimation."""
        if step % self.exp.record.status_every == 0:
            self._pending.append((_NEST, (step, np.array(demand, np.float64), np.array(supply), 0)))
