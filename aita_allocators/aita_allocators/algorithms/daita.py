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


@dataclass(frozen=True)
class DaitaParams:
    """DAITA adds nothing to AITA's knobs; the radio and ``gone_after`` are run settings."""

    aita: AitaParams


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
        free = ~obs.carrying & obs.active
        new = aita_step(state.aita, demand - supply, obs.robot_ids, obs.step, self.rng, self.params.aita, free)
        memory.note_self(obs.step, new.task, new.state, obs.work_done)
        batch = obs.robot_ids.shape[0]
        decision = Decision(task=new.task, state=new.state, potential=new.potential,
                            go_home=np.zeros(batch, bool), report=np.zeros(batch, bool), demand_belief=demand)
        return DaitaState(new, memory), decision

    def packets(self, state: DaitaState) -> Packets:
        """The whole memory of each hosted robot."""
        return state.memory.packets()
