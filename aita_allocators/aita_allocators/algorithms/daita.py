"""DAITA: distributed AITA. Each robot runs AITA on its own belief of demand and supply,
built from what it hears: its memory of every robot's task, state and cumulative work,
refreshed by gossip (every packet carries the sender's whole memory).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aita_allocators.core.aita import AitaParams, AitaState, aita_step
from aita_allocators.core.interface import Allocator, Decision, Observation, Packets
from aita_allocators.core.memory import Memory
from aita_allocators.core.typed_config import require, sub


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
    memory: Memory


class Daita(Allocator[DaitaState]):
    """Distributed ant-inspired task allocation."""

    name = "daita"
    Params = DaitaParams

    def initial_state(self, robot_ids: np.ndarray) -> DaitaState:
        """Resting, knowing nobody."""
        ids = np.asarray(robot_ids, np.int64)
        return DaitaState(AitaState.initial(ids.shape[0], 3), Memory.initial(ids, self.context.roster))

    def step(self, state: DaitaState, obs: Observation) -> tuple[DaitaState, Decision]:
        """Merge the packet heard, believe, run one AITA round. Updates ``state`` in place
        (the memory is large; copying it every step would dominate the cost)."""
        memory = state.memory
        memory.merge(obs.inbox)
        memory.note_self(obs.step, state.aita.task, state.aita.state, obs.work_done)
        demand = memory.demand(obs.step, self.context.demand)
        supply = memory.supply(obs.step, self.context.gone_after)
        params: DaitaParams = self.params  # type: ignore[assignment]
        free = ~obs.carrying & obs.active & (obs.step % params.round_period == 0)
        new = self._round(state, demand - supply, obs, free) if free.any() else state.aita
        memory.note_self(obs.step, new.task, new.state, obs.work_done)
        batch = obs.robot_ids.shape[0]
        decision = Decision(task=new.task, state=new.state, potential=new.potential,
                            go_home=np.zeros(batch, bool), report=np.zeros(batch, bool), demand_belief=demand)
        state.aita = new
        return state, decision

    def _round(self, state: DaitaState, deficit: np.ndarray, obs: Observation, free: np.ndarray) -> AitaState:
        """One AITA round of the free robots on their believed deficits (variants override)."""
        params: DaitaParams = self.params  # type: ignore[assignment]
        return aita_step(state.aita, deficit, obs.robot_ids, obs.step, self.rng, params.aita, free)

    def packets(self, state: DaitaState) -> Packets:
        """The whole memory of each hosted robot."""
        return state.memory.packets()
