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

from aita_allocators.core.interface import Allocator, Decision, Observation, Packets
from aita_allocators.core.memory import Memory
from aita_allocators.core.random import Stream
from aita_allocators.core.simple_states import decision_for, state_of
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
    memory: Memory


class ResponseThreshold(Allocator[ThresholdState]):
    """Response-threshold task allocation."""

    name = "threshold"
    Params = ThresholdParams

    def initial_state(self, robot_ids: np.ndarray) -> ThresholdState:
        """Idle, every threshold at its initial value."""
        ids = np.asarray(robot_ids, np.int64)
        p: ThresholdParams = self.params  # type: ignore[assignment]
        return ThresholdState(np.full(ids.shape[0], NO_TASK, np.int8),
                              np.full((ids.shape[0], N_TASKS), p.theta_initial),
                              Memory.initial(ids, self.context.roster))

    def step(self, state: ThresholdState, obs: Observation) -> tuple[ThresholdState, Decision]:
        """Engage or quit by threshold; learn thresholds if reinforced (memory in place)."""
        p: ThresholdParams = self.params  # type: ignore[assignment]
        memory = state.memory
        memory.merge(obs.inbox)
        memory.note_self(obs.step, state.task, state_of(state.task), obs.work_done)
        demand = memory.demand(obs.step, self.context.demand)
        supply = memory.supply(obs.step, self.context.gone_after)
        stimulus = np.maximum(demand - supply, 0.0)
        ids, step = obs.robot_ids, obs.step
        rows = np.arange(ids.shape[0])
        free = ~obs.carrying & obs.active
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
        memory.note_self(step, task, state_of(task), obs.work_done)
        return ThresholdState(task, theta_all, memory), decision_for(task, demand)

    def packets(self, state: ThresholdState) -> Packets:
        """The whole memory of each hosted robot."""
        return state.memory.packets()
