"""Dependent-task demand bookkeeping: what the colony still wants done, from the work done.

One resource is one unit of demand. Foraging demand starts at ``initial[0]`` and grows by
``increase`` every ``period`` steps; every delivered resource moves one unit of demand to
the next task (a forager's drop is a unit for nest processing, a nest processor's for
cleaning) and a cleaner's drop is fully processed. The world uses this with the true work
counters; robots and the nest use it with what they believe the counters are.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import N_TASKS


@dataclass(frozen=True)
class DemandParams:
    """The demand schedule known to everyone (set by the experimenter)."""

    initial: tuple[float, float, float]
    increase: float
    period: int

    def validate(self, prefix: str) -> None:
        require(self.period >= 1, sub(prefix, "period"), f"must be >= 1 step, got {self.period}")
        require(self.increase >= 0, sub(prefix, "increase"), f"must be >= 0, got {self.increase}")
        require(all(d >= 0 for d in self.initial), sub(prefix, "initial"), "demands must be >= 0")


def growth(params: DemandParams, step: int) -> float:
    """Foraging demand added by the schedule up to ``step``."""
    return params.increase * (step // params.period)


def demand_from_work(params: DemandParams, step: int, total_work: np.ndarray) -> np.ndarray:
    """Demand per task given the colony's cumulative work per task (``[..., 3]``)."""
    if np.ndim(total_work) == 1:
        # One set of totals (the world's, every step): the same float operations on Python
        # floats, ~1 us instead of ~15 for nine operations on three-element arrays.
        w0, w1, w2 = np.asarray(total_work, dtype=np.float64).tolist()
        i0, i1, i2 = params.initial
        return np.array([i0 + growth(params, step) - w0, i1 + w0 - w1, i2 + w1 - w2])
    work = np.asarray(total_work, dtype=np.float64)
    demand = np.empty(work.shape[:-1] + (N_TASKS,), dtype=np.float64)
    demand[..., 0] = params.initial[0] + growth(params, step) - work[..., 0]
    demand[..., 1] = params.initial[1] + work[..., 0] - work[..., 1]
    demand[..., 2] = params.initial[2] + work[..., 1] - work[..., 2]
    return demand


@nb.njit(cache=True, inline="always")
def demand_of_totals(initial_0: float, initial_1: float, initial_2: float, grown: float, w0: float, w1: float,
                     w2: float) -> tuple[float, float, float]:
    """:func:`demand_from_work` for one set of work totals inside compiled loops (the same float
    operations in the same order; ``grown`` is :func:`growth`)."""
    return initial_0 + grown - w0, initial_1 + w0 - w1, initial_2 + w1 - w2
