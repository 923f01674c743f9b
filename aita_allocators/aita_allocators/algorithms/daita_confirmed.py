"""DAITA on confirmed feedback: a robot joins, climbs, steps down or leaves only after two
agreeing samples of its believed deficit (:mod:`aita_allocators.core.confirmed`), which damps
the swinging that a noisy or stale belief causes. Its feedback kind is set in
``allocators.daita_confirmed.aita.feedback`` (sigmoid by default)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aita_allocators.algorithms.daita import Daita, DaitaState
from aita_allocators.core.aita import AitaState
from aita_allocators.core.confirmed import confirmed_step
from aita_allocators.core.interface import Observation
from aita_allocators.core.vocabulary import N_TASKS


@dataclass
class ConfirmedState(DaitaState):
    """DAITA's state plus each robot's last feedback sample per task."""

    last_lack: np.ndarray  # bool [B, T]


class DaitaConfirmed(Daita):
    """DAITA that acts only on two agreeing feedback samples."""

    name = "daita_confirmed"

    def initial_state(self, robot_ids: np.ndarray) -> ConfirmedState:
        """Resting, knowing nobody, no sample yet (read as OVERLOAD)."""
        base = super().initial_state(robot_ids)
        return ConfirmedState(base.aita, base.memory, base.accept_from,
                              np.zeros((np.asarray(robot_ids).shape[0], N_TASKS), bool))

    def _round(self, state: DaitaState, deficit: np.ndarray, obs: Observation, free: np.ndarray) -> AitaState:
        assert isinstance(state, ConfirmedState)
        new, state.last_lack = confirmed_step(state.aita, state.last_lack, deficit, obs.robot_ids, obs.step, self.rng,
                                              self.params.aita, free)
        return new
