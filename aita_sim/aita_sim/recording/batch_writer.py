"""Write :class:`~aita_sim.recording.step_batch.StepBatch` es into a rosbag2 MCAP folder.

Each message type of a batch is serialised in one pass (:mod:`aita_sim.recording.cdr`), the
viewers' topics beside each snapshot by :mod:`aita_sim.recording.viewer_records`, and the
batch's records go to the bag in one write, in the order the entries
came: the bag holds the bytes that writing each message at once would (a test compares).
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aita_allocators import graph as topics
from aita_sim.recording import messages
from aita_sim.recording.bag import BagWriter
from aita_sim.recording.cdr import Serializer
from aita_sim.recording.step_batch import NEST, RADIO, SNAPSHOT, STATUSES, STEP, StepBatch
from aita_sim.recording.viewer_records import RecordedScene
from aita_sim.world.arena import Arena, ArenaParams


@dataclass(frozen=True)
class WriterSetup:
    """What a bag's writer needs of its run: the bag folder, the roster, whether the nest's
    view is recorded, the step's length and what the viewers draw."""

    path: Path
    robots: int
    uses_nest: bool
    dt: float
    robot_radius: float
    arena: ArenaParams


class BatchWriter:
    """A context manager writing step batches of a run into its bag."""

    def __init__(self, setup: WriterSetup) -> None:
        self.dt = setup.dt
        self.bag = BagWriter(setup.path, topics.recorded_topics(setup.robots, setup.uses_nest))
        self.cdr = Serializer()
        self.scene = RecordedScene(self.cdr.store, setup.robot_radius, Arena.from_params(setup.arena))

    def __enter__(self) -> BatchWriter:
        self.bag.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self.bag.__exit__(*exc)

    def write(self, batch: StepBatch) -> None:
        """Serialise a batch and append its records to the bag."""
        if not len(batch):
            return
        dt, cdr = self.dt, self.cdr
        kinds, steps = batch.kinds, batch.steps
        of_kind: Mapping[int, np.ndarray] = {kind: steps[kinds == kind] for kind in (STEP, NEST, RADIO, STATUSES)}
        clocks = iter(cdr.clocks(of_kind[STEP].tolist(), dt))
        demand_supply = iter(cdr.demand_supplies(of_kind[STEP], batch.demand, batch.supply, batch.processed, dt))
        nest = iter(cdr.demand_supplies(of_kind[NEST], batch.nest_demand, batch.nest_supply,
                                           np.zeros(len(of_kind[NEST]), np.int64), dt))
        radio = iter(cdr.radio_stats_of(of_kind[RADIO], batch.radio))
        # All the batch's statuses in one pass, each row with its own step.
        statuses = iter(cdr.statuses(batch.statuses, np.repeat(of_kind[STATUSES], batch.status_counts)))
        rows_of = iter(batch.status_counts.tolist())
        snapshots = iter(batch.snapshots)
        records: list[tuple[str, int, bytes | memoryview]] = []
        for kind, step in zip(kinds.tolist(), steps.tolist()):
            stamp = messages.stamp_ns(step, dt)
            if kind == STEP:
                records.append((topics.CLOCK, stamp, next(clocks)))
                records.append((topics.DEMAND_SUPPLY, stamp, next(demand_supply)))
            elif kind == RADIO:
                records.append((topics.RADIO_STATS, stamp, next(radio)))
            elif kind == STATUSES:
                records.extend((topics.status_topic(robot), stamp, data)
                               for robot, data in (next(statuses) for _ in range(next(rows_of))))
            elif kind == NEST:
                records.append((topics.NEST_VIEW, stamp, next(nest)))
            else:
                assert kind == SNAPSHOT
                snapshot, data = cdr.snapshot_of(step, next(snapshots), dt)
                records.append((topics.SNAPSHOT, stamp, data))
                # As the ROS recorder does: the viewers' poses and markers, built from the snapshot.
                records.extend((topic, stamp, data) for topic, data in zip(
                    (topics.POSES, topics.MARKERS, topics.RESOURCES), self.scene.serialized(snapshot, dt)))
        self.bag.write_many(records)
