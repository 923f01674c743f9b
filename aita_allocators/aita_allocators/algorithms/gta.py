"""GTA, greedy task allocation on the DAITA-style shared belief.

``herd`` (the thesis' system): every free robot takes the task of largest believed demand,
which sends the whole swarm to the same task. ``sequential``: the robots the belief counts
are assigned one by one, in id order, to the task of largest residual deficit, each
assignment using up one unit; robots left when no deficit remains stay idle.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from aita_allocators.core.interface import Allocator, Decision, Observation, Packets
from aita_allocators.core.memory import Memory
from aita_allocators.core.simple_states import decision_for, state_of
from aita_allocators.core.vocabulary import NO_TASK


@dataclass(frozen=True)
class GtaParams:
    """Which greedy rule."""

    variant: Literal["herd", "sequential"]


@dataclass
class GtaState:
    """Current task and the shared-belief memory."""

    task: np.ndarray  # int8 [B]
    memory: Memory


def sequential_greedy(residual: np.ndarray, rank: np.ndarray) -> np.ndarray:
    """Task of the robot at ``rank`` (0-based) in the greedy sequence of each row of
    ``residual`` [B, T]: repeatedly take the argmax (lowest index on ties) and lower it by one;
    NO_TASK once no entry is positive."""
    r = residual.astype(np.float64).copy()
    out = np.full(r.shape[0], NO_TASK, np.int8)
    rows = np.arange(r.shape[0])
    for j in range(int(rank.max(initial=-1)) + 1):
        best = np.argmax(r, axis=1)
        positive = r[rows, best] > 0
        pick = (rank == j) & positive
        out[pick] = best[pick]
        r[rows[positive], best[positive]] -= 1
    return out


class Gta(Allocator[GtaState]):
    """Greedy task allocation."""

    name = "gta"
    Params = GtaParams

    def initial_state(self, robot_ids: np.ndarray) -> GtaState:
        """Idle, knowing nobody."""
        ids = np.asarray(robot_ids, np.int64)
        return GtaState(np.full(ids.shape[0], NO_TASK, np.int8), Memory.initial(ids, self.context.roster))

    def step(self, state: GtaState, obs: Observation) -> tuple[GtaState, Decision]:
        """Merge the packet heard, then take the greedy task if free (memory updated in place)."""
        params: GtaParams = self.params  # type: ignore[assignment]
        memory = state.memory
        memory.merge(obs.inbox)
        memory.note_self(obs.step, state.task, state_of(state.task), obs.work_done)
        demand = memory.demand(obs.step, self.context.demand)
        if params.variant == "herd":
            best = np.argmax(demand, axis=1)
            greedy = np.where(demand.max(axis=1) > 0, best, NO_TASK)
        else:
            counted = memory.counted(obs.step, self.context.gone_after)
            rows = np.arange(obs.robot_ids.shape[0])
            counted[rows, obs.robot_ids] = True
            # Rank = number of counted robots with a smaller id.
            before = np.arange(self.context.roster)[None, :] < obs.robot_ids[:, None]
            rank = (counted & before).sum(axis=1)
            greedy = sequential_greedy(demand, rank)
        free = ~obs.carrying & obs.active
        task = np.where(free, greedy, state.task).astype(np.int8)
        memory.note_self(obs.step, task, state_of(task), obs.work_done)
        return GtaState(task, memory), decision_for(task, demand)

    def packets(self, state: GtaState) -> Packets:
        """The whole memory of each hosted robot."""
        return state.memory.packets()
