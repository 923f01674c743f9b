"""DAITA with the thesis' own improvement ideas as options (its "future work"):

- ``reassign_every``: every N steps every free robot drops its task and rests, so the whole
  swarm is reassigned from scratch by the next rounds (a periodic global reassignment that
  clears robots stuck on a task the belief no longer supports). null: never.
- ``idle_random``: a resting robot that believes every task satisfied takes a random task
  as a temporary worker instead of idling (idle hands forage ahead of the demand).

Each is off unless set; both keep DAITA's gossip and rounds.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aita_allocators.algorithms.daita import Daita, DaitaParams, DaitaState
from aita_allocators.core.aita import AitaState, aita_step
from aita_allocators.core.interface import Observation
from aita_allocators.core.random import Stream
from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import N_TASKS, NO_TASK, State


@dataclass(frozen=True)
class DaitaPlusParams(DaitaParams):
    """DAITA's parameters plus the two options."""

    reassign_every: int | None
    idle_random: bool

    def validate(self, prefix: str) -> None:
        super().validate(prefix)
        if self.reassign_every is not None:
            require(self.reassign_every >= self.round_period, sub(prefix, "reassign_every"),
                    "must be >= round_period (or null)")


class DaitaPlus(Daita):
    """DAITA with periodic global reassignment and busy idlers."""

    name = "daita_plus"
    Params = DaitaPlusParams

    @property
    def options(self) -> DaitaPlusParams:
        """DAITA's parameters with the two options (``Params`` is :class:`DaitaPlusParams`)."""
        assert isinstance(self.params, DaitaPlusParams)
        return self.params

    def _round(self, state: DaitaState, deficit: np.ndarray, obs: Observation, free: np.ndarray) -> AitaState:
        params = self.options
        current = state.aita
        if params.reassign_every is not None and obs.step > 0 and obs.step % params.reassign_every == 0:
            current = current.copy()
            current.state[free] = int(State.RESTING)
            current.task[free] = NO_TASK
            current.potential[free] = 0
        new = aita_step(current, deficit, obs.robot_ids, obs.step, self.rng, params.aita, free)
        if params.idle_random:
            idle = free & (new.state == int(State.RESTING)) & (deficit <= 0).all(axis=1)
            if idle.any():
                pick = self.rng.integers(Stream.RND_TASK, obs.robot_ids, obs.step, N_TASKS)[:, 0]
                new.task = np.where(idle, pick, new.task).astype(np.int8)
                new.state = np.where(idle, int(State.TEMP_WORKER), new.state).astype(np.int8)
        return new
