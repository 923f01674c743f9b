"""A run's recorded values of consecutive steps, kept as arrays by message type.

The in-process engine keeps what each step leaves to record (copies of the world's and the
allocators' arrays) in a :class:`StepBatchBuilder`; every ``record.batch_steps`` steps it
becomes one :class:`StepBatch`: a few arrays per message type plus the order in which the
entries came, so that the writer (:mod:`aita_sim.recording.batch_writer`, in this process or
in its own) serialises each type in one pass and writes the bag's records in that order. A
batch is plain numpy and dataclasses: it pickles in one piece to the writer process.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from aita_allocators.ros import status_rows
from aita_allocators.ros.status_rows import StatusTable
from aita_sim.radio import RadioCounts
from aita_sim.world.model import WorldState

# What an entry of the batch is, in the order they came.
STEP, SNAPSHOT, STATUSES, NEST, RADIO = range(5)

# The world snapshot's arrays, by WorldSnapshot field (as cdr's snapshot fills them).
SnapshotValues = dict[str, np.ndarray]


def snapshot_values(world: WorldState) -> SnapshotValues:
    """The world's WorldSnapshot arrays now, in the message's types (new arrays)."""
    return {"robot_x": world.pos[:, 0].astype(np.float32), "robot_y": world.pos[:, 1].astype(np.float32),
            "robot_theta": world.heading.astype(np.float32), "robot_task": world.task.astype(np.int8),
            "robot_state": world.state.astype(np.uint8), "robot_carrying": world.carrying >= 0,
            "robot_active": world.active & ~world.failed, "robot_distance": world.distance.astype(np.float32),
            "robot_activity_changes": world.activity_changes.astype(np.uint32),
            "robot_task_changes": world.task_changes.astype(np.uint32),
            "resource_x": world.res_pos[:, 0].astype(np.float32),
            "resource_y": world.res_pos[:, 1].astype(np.float32), "resource_stage": world.res_stage.astype(np.uint8)}


@dataclass
class StepBatch:
    """Entries ``i`` of ``kinds``/``steps`` in the order they came; the values of each kind's
    entries in that kind's arrays, in the same order."""

    kinds: np.ndarray  # int8 [E]: STEP, SNAPSHOT, STATUSES, NEST or RADIO
    steps: np.ndarray  # int64 [E]
    demand: np.ndarray  # float64 [S, 3]: the true demand of each STEP entry
    supply: np.ndarray  # int64 [S, 3]
    processed: np.ndarray  # int64 [S]
    radio: np.ndarray  # int64 [R, 5]: sent, lost, out_of_range, dropped_capacity, delivered
    statuses: StatusTable  # the rows of every STATUSES entry, back to back
    status_counts: np.ndarray  # int64 [T]: rows of each STATUSES entry
    nest_demand: np.ndarray  # float64 [M, 3]: the nest's view of each NEST entry
    nest_supply: np.ndarray  # int64 [M, 3]
    snapshots: list[SnapshotValues]  # one per SNAPSHOT entry

    def __len__(self) -> int:
        return int(self.kinds.shape[0])


@dataclass
class StepBatchBuilder:
    """The entries of steps not written yet (each value a copy, or an array no one changes)."""

    kinds: list[int] = field(default_factory=list)
    steps: list[int] = field(default_factory=list)
    demand: list[np.ndarray] = field(default_factory=list)
    supply: list[np.ndarray] = field(default_factory=list)
    processed: list[int] = field(default_factory=list)
    radio: list[tuple[int, int, int, int, int]] = field(default_factory=list)
    statuses: list[StatusTable] = field(default_factory=list)
    nest_demand: list[np.ndarray] = field(default_factory=list)
    nest_supply: list[np.ndarray] = field(default_factory=list)
    snapshots: list[SnapshotValues] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.kinds)

    def step(self, step: int, demand: np.ndarray, supply: np.ndarray, processed: int) -> None:
        """The world's side of a step: true demand and supply (/clock goes with it)."""
        self.kinds.append(STEP)
        self.steps.append(step)
        self.demand.append(demand)
        self.supply.append(supply)
        self.processed.append(processed)

    def snapshot(self, step: int, values: SnapshotValues) -> None:
        """A world snapshot (the viewers' topics go with it)."""
        self.kinds.append(SNAPSHOT)
        self.steps.append(step)
        self.snapshots.append(values)

    def status_rows(self, step: int, rows: StatusTable) -> None:
        """Every talking robot's status of a step, as rows."""
        self.kinds.append(STATUSES)
        self.steps.append(step)
        self.statuses.append(rows)

    def nest(self, step: int, demand: np.ndarray, supply: np.ndarray) -> None:
        """The nest's view of a step."""
        self.kinds.append(NEST)
        self.steps.append(step)
        self.nest_demand.append(demand)
        self.nest_supply.append(supply)

    def radio_counts(self, step: int, counts: RadioCounts) -> None:
        """The radio's counts of a step."""
        self.kinds.append(RADIO)
        self.steps.append(step)
        self.radio.append((counts.sent, counts.lost, counts.out_of_range, counts.dropped_capacity, counts.delivered))

    def take(self) -> StepBatch:
        """The entries kept so far as one batch; the builder starts empty again."""
        batch = StepBatch(
            kinds=np.array(self.kinds, np.int8), steps=np.array(self.steps, np.int64),
            demand=_stacked(self.demand, np.float64), supply=_stacked(self.supply, np.int64),
            processed=np.array(self.processed, np.int64), radio=np.array(self.radio, np.int64).reshape(-1, 5),
            statuses=status_rows.concat(self.statuses),
            status_counts=np.array([len(rows) for rows in self.statuses], np.int64),
            nest_demand=_stacked(self.nest_demand, np.float64), nest_supply=_stacked(self.nest_supply, np.int64),
            snapshots=self.snapshots)
        for name in vars(self):
            setattr(self, name, [])
        return batch


def _stacked(rows: list[np.ndarray], dtype: type) -> np.ndarray:
    """Rows of three values as one [len, 3] array."""
    return np.array(rows, dtype).reshape(len(rows), -1) if rows else np.zeros((0, 3), dtype)
