"""RND: every ``period`` steps a robot that is not carrying takes a uniformly random task.

The thesis' lower bound: no communication, no knowledge of the world.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aita_allocators.core.interface import Allocator, Decision, Observation, Packets
from aita_allocators.core.random import Stream
from aita_allocators.core.simple_states import decision_for
from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import N_TASKS, NO_TASK


@dataclass(frozen=True)
class RndParams:
    """How often a robot draws a new task (thesis: 600 steps)."""

    period: int

    def validate(self, prefix: str) -> None:
        require(self.period >= 1, sub(prefix, "period"), "must be >= 1 step")


@dataclass
class RndState:
    """Current task and when the next draw is due."""

    task: np.ndarray  # int8 [B]
    next_draw: np.ndarray  # int64 [B]


class Rnd(Allocator[RndState, RndParams]):
    """Random task allocation."""

    name = "rnd"
    Params = RndParams
    broadcasts = False

    def initial_state(self, robot_ids: np.ndarray) -> RndState:
        """No task yet; the first draw is at step 0."""
        batch = np.asarray(robot_ids).shape[0]
        return RndState(np.full(batch, NO_TASK, np.int8), np.zeros(batch, np.int64))

    def step(self, state: RndState, obs: Observation) -> tuple[RndState, Decision]:
        """Draw a task for robots whose period is over and that are free."""
        params = self.params
        due = (obs.step >= state.next_draw) & ~obs.carrying & obs.active
        if not due.any():
            # Most steps nobody's period is over (600 steps in the thesis): no draws needed.
            return state, decision_for(state.task)
        drawn = self.rng.integers(Stream.RND_TASK, obs.robot_ids, obs.step, N_TASKS)[:, 0]
        task = np.where(due, drawn, state.task).astype(np.int8)
        next_draw = np.where(due, obs.step + params.period, state.next_draw)
        return RndState(task, next_draw), decision_for(task)

    def packets(self, state: RndState) -> Packets:
        """RND robots do not talk."""
        return self.no_packets()
