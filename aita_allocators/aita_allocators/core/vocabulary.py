"""The domain's words as constants: tasks, AITA states, feedback.

Values match the constants of ``aita_msgs/Assignment`` so arrays convert to messages as is.
"""
from __future__ import annotations

from enum import IntEnum

import numpy as np


class Task(IntEnum):
    """The three dependent tasks; "no task" is :data:`NO_TASK`, not a task."""

    FORAGING = 0
    NEST_PROCESSING = 1
    CLEANING = 2


NO_TASK = -1
N_TASKS = len(Task)
TASK_NAMES = tuple(t.name.lower() for t in Task)


class State(IntEnum):
    """AITA worker states (Cornejo et al. 2014). Only the two worker states work."""

    RESTING = 0
    FIRST_RESERVE = 1
    SECOND_RESERVE = 2
    TEMP_WORKER = 3
    CORE_WORKER = 4


N_STATES = len(State)
STATE_NAMES = tuple(s.name.lower() for s in State)


# States from this one on supply work to their task (TEMP_WORKER and CORE_WORKER).
FIRST_WORKING_STATE = int(State.TEMP_WORKER)


def is_working(state: np.ndarray) -> np.ndarray:
    """True where a state supplies work to its task (TempWorker or CoreWorker)."""
    return state >= FIRST_WORKING_STATE


def supply(task: np.ndarray, state: np.ndarray, counted: np.ndarray | None = None) -> np.ndarray:
    """Robots working on each task: ``w[t]``. ``counted`` masks robots that count at all."""
    working = is_working(state) & (task >= 0)
    if counted is not None:
        working &= counted
    return np.bincount(task[working], minlength=N_TASKS)[:N_TASKS]
