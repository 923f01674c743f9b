"""What the in-process engine records each step: demand/supply, radio counts and /clock every
step, statuses and snapshots at their decimation, kept as arrays and written a batch of steps
at a time by :mod:`aita_sim.recording.batch_writer`, in this process or (``record.writer:
process``) in a writer process of its own."""
from __future__ import annotations

from pathlib import Path
from typing import Protocol

import numpy as np

from aita_allocators.algorithms import uses_nest
from aita_allocators.core.interface import Decision, OwnStatus, Packets
from aita_allocators.ros import status_rows
from aita_sim.config import Experiment
from aita_sim.radio import RadioCounts
from aita_sim.recording.batch_writer import BatchWriter, WriterSetup
from aita_sim.recording.step_batch import StepBatch, StepBatchBuilder, snapshot_values
from aita_sim.recording.writer_process import RecordingError, WriterProcess
from aita_sim.world.model import Tally, World


class _Sink(Protocol):
    def write(self, batch: StepBatch) -> None: ...


class StepRecorder:
    """Writes a run's bag (a rosbag2 MCAP folder) from what each step hands it.

    Each step's values are kept (copies) and handed on ``record.batch_steps`` steps at a time
    as one :class:`~aita_sim.recording.step_batch.StepBatch`: each message type's serializer
    runs over the whole batch at once and the batch's records go to the bag in one write, in
    the order they came. The bag holds the same messages as writing each at once, and the
    same whichever process writes it (tests compare)."""

    def __init__(self, path: Path, exp: Experiment) -> None:
        self.exp = exp
        self.dt = exp.run.dt
        self._kept = StepBatchBuilder()
        self._steps_kept = 0
        setup = WriterSetup(path=Path(path), robots=exp.run.robots, uses_nest=uses_nest(exp.run.allocator),
                            dt=exp.run.dt, robot_radius=exp.world.robot.radius, arena=exp.world.arena)
        self._process: WriterProcess | None = None
        self._inline: BatchWriter | None = None
        self._sink: _Sink
        if exp.record.writer == "process":
            self._sink = self._process = WriterProcess(setup)
        else:
            self._sink = self._inline = BatchWriter(setup)

    def __enter__(self) -> StepRecorder:
        if self._inline is not None:
            self._inline.__enter__()
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        if exc_type is RecordingError and self._process is not None:
            self._process.kill()  # nothing more reaches the bag
            return
        try:
            self.flush()
        finally:
            if self._process is not None:
                self._process.close()
            elif self._inline is not None:
                self._inline.__exit__(exc_type, *exc)

    @property
    def writer_pid(self) -> int | None:
        """The writer process's id (None: this process writes)."""
        return self._process.pid if self._process is not None else None

    def flush(self) -> None:
        """Hand everything kept so far to the writer."""
        if len(self._kept):
            self._steps_kept = 0
            self._sink.write(self._kept.take())

    def drain(self) -> None:
        """Hand everything kept so far to the writer and wait until it is in the bag."""
        self.flush()
        if self._process is not None:
            self._process.drain()

    def world(self, world: World, demand: np.ndarray, tally: Tally, force_snapshot: bool = False) -> None:
        """The world's side of a step (``tally`` is the world's now): clock, true demand and
        supply, maybe a snapshot."""
        if self._steps_kept >= self.exp.record.batch_steps:
            self.flush()
        self._steps_kept += 1
        step = world.state.step
        # ``demand`` and the tally's supply are new arrays each step: kept as they are.
        self._kept.step(step, demand, tally.supply, tally.processed)
        if force_snapshot or step % self.exp.record.snapshot_every == 0:
            self._kept.snapshot(step, snapshot_values(world.state))

    def radio(self, step: int, counts: RadioCounts) -> None:
        """The radio's counts of a step."""
        self._kept.radio_counts(step, counts)

    def statuses(self, step: int, world: World, packets: Packets | OwnStatus, decision: Decision,
                 talking: np.ndarray) -> None:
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
        self._kept.status_rows(step, status_rows.table(
            robots, np.ones(robots.shape[0], bool), decision, packets,
            np.stack([s.pos[robots, 0], s.pos[robots, 1], s.heading[robots]], axis=1), s.carrying[robots] >= 0,
            s.work[robots]))

    def nest(self, step: int, demand: np.ndarray, supply: np.ndarray) -> None:
        """The nest's view (CAITA), at the status decimation."""
        if step % self.exp.record.status_every == 0:
            self._kept.nest(step, np.array(demand, np.float64), np.array(supply))
