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

from aita_allocators.core.gossip import Belief, TaskGossipAllocator, TaskState
from aita_allocators.core.interface import Observation
from aita_allocators.core.vocabulary import NO_TASK


@dataclass(frozen=True)
class GtaParams:
    """Which greedy rule."""

    variant: Literal["herd", "sequential"]
    # herd: a robot takes the most demanded task even when no task is believed to lack anyone
    # (never idle; ties to foraging), as the thesis' program does.
    never_idle: bool
    # What a packet carries: the sender's whole table (table) or only its own status.
    gossip: Literal["table", "own_status"]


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


class Gta(TaskGossipAllocator[GtaParams]):
    """Greedy task allocation."""

    name = "gta"
    Params = GtaParams

    def act(self, state: TaskState, obs: Observation, belief: Belief, free: np.ndarray) -> TaskState:
        """Free robots take the greedy task."""
        demand = belief.demand
        if self.params.variant == "herd":
            best = np.argmax(demand, axis=1)
            greedy = best if self.params.never_idle else np.where(demand.max(axis=1) > 0, best, NO_TASK)
        else:
            counted = belief.counted()
            rows = np.arange(obs.robot_ids.shape[0])
            counted[rows, obs.robot_ids] = True
            # Rank = number of counted robots with a smaller id.
            before = np.arange(self.context.roster)[None, :] < obs.robot_ids[:, None]
            rank = (counted & before).sum(axis=1)
            greedy = sequential_greedy(demand, rank)
        return TaskState(np.where(free, greedy, state.task).astype(np.int8), state.memory)
