"""Helpers for allocators without AITA states: working robots report CORE_WORKER, idle RESTING."""
from __future__ import annotations

import numba as nb
import numpy as np

from aita_allocators.core.interface import Decision
from aita_allocators.core.vocabulary import N_TASKS, State

# The state of each task label, NO_TASK (-1) first: one lookup, as this runs several times a step.
_STATE_OF_LABEL = np.array([State.RESTING] + [State.CORE_WORKER] * N_TASKS, np.int8)


def state_of(task: np.ndarray) -> np.ndarray:
    """CORE_WORKER where a task is set, RESTING where none."""
    return _STATE_OF_LABEL[np.asarray(task, np.int64) + 1]


_RESTING, _CORE = int(State.RESTING), int(State.CORE_WORKER)


@nb.njit(cache=True)
def compiled_state_of(task: np.ndarray) -> np.ndarray:
    """:func:`state_of` inside a compiled step (the whole-table steps of threshold, PSI, GTA)."""
    out = np.empty(task.shape[0], np.int8)
    for b in range(task.shape[0]):
        out[b] = _CORE if task[b] >= 0 else _RESTING
    return out


def decision_for(task: np.ndarray, demand_belief: np.ndarray | None = None,
                 state: np.ndarray | None = None) -> Decision:
    """The decision of an allocator that only picks tasks (``state``: :func:`state_of` the
    task, when the caller has it already)."""
    batch = task.shape[0]
    belief = np.full((batch, N_TASKS), np.nan) if demand_belief is None else demand_belief
    return Decision(task=task.astype(np.int8), state=state_of(task) if state is None else state,
                    potential=np.zeros((batch, N_TASKS), np.int16),
                    go_home=np.zeros(batch, bool), report=np.zeros(batch, bool), demand_belief=belief)
