"""DAITA: distributed AITA. Each robot runs AITA on its own belief of demand and supply,
built from what it hears: its memory of every robot's task, state and cumulative work,
refreshed by gossip (every packet carries the sender's whole memory).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from aita_allocators.core.aita import AitaParams, AitaState, aita_step
from aita_allocators.core.gossip import Belief, GossipAllocator
from aita_allocators.core.gossip_table import GossipTable
from aita_allocators.core.interface import Decision, Observation
from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import N_TASKS


@dataclass(frozen=True)
class DaitaParams:
    """AITA's knobs, and how often a robot runs its round."""

    aita: AitaParams
    # Steps between two AITA rounds. Gossip needs a few steps to spread a change through the
    # swarm (one packet per robot per step); rounds faster than that act on stale supply and
    # the swarm overshoots back and forth.
    round_period: int

    def validate(self, prefix: str) -> None:
        require(self.round_period >= 1, sub(prefix, "round_period"), "must be >= 1 step")


@dataclass
class DaitaState:
    """AITA state plus memory, per hosted robot."""

    aita: AitaState
    memory: GossipTable


class Daita(GossipAllocator[DaitaState, DaitaParams]):
    """Distributed ant-inspired task allocation."""

    name = "daita"
    # ClassVar[type[Any]]: variants (daita_plus) bring a subclass of DaitaParams.
    Params: ClassVar[type[Any]] = DaitaParams

    def initial_state(self, robot_ids: np.ndarray) -> DaitaState:
        """Resting, knowing nobody."""
        ids = np.asarray(robot_ids, np.int64)
        return DaitaState(AitaState.initial(ids.shape[0], N_TASKS), GossipTable.initial(ids, self.context.roster))

    def round_period(self) -> int:
        """Rounds wait for gossip to spread (see :class:`DaitaParams`)."""
        return self.params.round_period

    def labels(self, state: DaitaState) -> tuple[np.ndarray, np.ndarray]:
        """The AITA task and state."""
        return state.aita.task, state.aita.state

    def act(self, state: DaitaState, obs: Observation, belief: Belief, free: np.ndarray) -> DaitaState:
        """One AITA round of the free robots on their believed deficits (the state in place)."""
        if free.any():
            state.aita = self._round(state, belief.deficit(), obs, free)
        return state

    def decide(self, state: DaitaState, belief: Belief) -> Decision:
        """The AITA task, state and potentials; the believed demand."""
        batch = state.aita.task.shape[0]
        return Decision(task=state.aita.task, state=state.aita.state, potential=state.aita.potential,
                        go_home=np.zeros(batch, bool), report=np.zeros(batch, bool), demand_belief=belief.demand)

    def _round(self, state: DaitaState, deficit: np.ndarray, obs: Observation, free: np.ndarray) -> AitaState:
        """One AITA round of the free robots on their believed deficits (variants override)."""
        return aita_step(state.aita, deficit, obs.robot_ids, obs.step, self.rng, self.params.aita, free)
