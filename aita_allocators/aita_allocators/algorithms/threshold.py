"""Response threshold (Bonabeau, Theraulaz and Deneubourg 1996) on the shared belief.

An idle robot considers one task at random and engages with probability
``s^2 / (s^2 + theta^2)``, the stimulus ``s`` being its believed deficit of that task; a
working robot quits with probability ``p_quit`` per step. Thresholds are fixed, or
reinforced: lowered by ``learn`` on the task worked, raised by ``forget`` on the others,
clipped to ``[theta_min, theta_max]``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from aita_allocators.core.gossip import Belief, GossipAllocator, task_labels
from aita_allocators.core.gossip_table import GossipTable
from aita_allocators.core.interface import Observation
from aita_allocators.core.random import Stream
from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import N_TASKS, NO_TASK


@dataclass(frozen=True)
class ThresholdParams:
    """Thresholds and their learning."""

    thresholds: Literal["fixed", "reinforced"]
    theta_initial: float
    theta_min: float
    theta_max: float
    learn: float
    forget: float
    p_quit: float

    def validate(self, prefix: str) -> None:
        require(0 <= self.theta_min <= self.theta_initial <= self.theta_max, sub(prefix, "theta_initial"),
                "must satisfy theta_min <= theta_initial <= theta_max")
        require(0.0 <= self.p_quit <= 1.0, sub(prefix, "p_quit"), "must be a probability in [0, 1]")


@dataclass
class ThresholdState:
    """Current task, per-task thresholds, memory."""

    task: np.ndarray
    theta: np.ndarray  # [B, 3]
    memory: GossipTable


class ResponseThreshold(GossipAllocator[ThresholdState, ThresholdParams]):
    """Response-threshold task allocation."""

    name = "threshold"
    Params = ThresholdParams

    def initial_state(self, robot_ids: np.ndarray) -> ThresholdState:
        """Idle, every threshold at its initial value."""
        ids = np.asarray(robot_ids, np.int64)
        return ThresholdState(np.full(ids.shape[0], NO_TASK, np.int8),
                              np.full((ids.shape[0], N_TASKS), self.params.theta_initial),
                              GossipTable.initial(ids, self.context.roster))

    def labels(self, state: ThresholdState) -> tuple[np.ndarray, np.ndarray]:
        """The task held; working robots are CORE_WORKERs."""
        return task_labels(state.task)

    def act(self, state: ThresholdState, obs: Observation, belief: Belief, free: np.ndarray) -> ThresholdState:
        """Engage or quit by threshold; learn thresholds if reinforced."""
        p = self.params
        stimulus = np.maximum(belief.deficit(), 0.0)
        ids, step = obs.robot_ids, obs.step
        rows = np.arange(ids.shape[0])
        considered = self.rng.integers(Stream.THRESHOLD_TASK, ids, step, N_TASKS)[:, 0]
        s = stimulus[rows, considered]
        theta = state.theta[rows, considered]
        denominator = s * s + theta * theta
        p_engage = np.where(denominator > 0, s * s / np.where(denominator > 0, denominator, 1.0), 0.0)
        engage = free & (state.task < 0) & (self.rng.uniform(Stream.THRESHOLD_ENGAGE, ids, step)[:, 0] < p_engage)
        quit_ = free & (state.task >= 0) & (self.rng.uniform(Stream.THRESHOLD_QUIT, ids, step)[:, 0] < p.p_quit)
        task = np.where(engage, considered, np.where(quit_, NO_TASK, state.task)).astype(np.int8)
        theta_all = state.theta
        if p.thresholds == "reinforced":
            worked = np.zeros_like(theta_all, dtype=bool)
            working = task >= 0
            worked[rows[working], task[working]] = True
            theta_all = np.clip(np.where(worked, theta_all - p.learn, theta_all + p.forget), p.theta_min, p.theta_max)
        return ThresholdState(task, theta_all, state.memory)
