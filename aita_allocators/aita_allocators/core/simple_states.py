"""Helpers for allocators without AITA states: working robots report CORE_WORKER, idle RESTING."""
from __future__ import annotations

import numpy as np

from aita_allocators.core.interface import Decision
from aita_allocators.core.vocabulary import N_TASKS, State

# Plain ints: IntEnum attribute access costs a Python call each time, and this runs every step.
_CORE, _RESTING = int(State.CORE_WORKER), int(State.RESTING)


def state_of(task: np.ndarray) -> np.ndarray:
    """CORE_WORKER where a task is set, RESTING where none."""
    return np.where(task >= 0, np.int8(_CORE), np.int8(_RESTING))


def decision_for(task: np.ndarray, demand_belief: np.ndarray | None = None) -> Decision:
    """The decision of an allocator that only picks tasks."""
    batch = task.shape[0]
    belief = np.full((batch, N_TASKS), np.nan) if demand_belief is None else demand_belief
    return Decision(task=task.astype(np.int8), state=state_of(task), potential=np.zeros((batch, N_TASKS), np.int16),
                    go_home=np.zeros(batch, bool), report=np.zeros(batch, bool), demand_belief=belief)
