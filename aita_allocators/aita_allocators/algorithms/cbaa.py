"""CBAA, the consensus-based auction algorithm for single assignment (Choi, Brunet and How,
2009), on units of task demand.

Each task t offers ``ceil(d_t)`` slots, d_t the robot's believed demand. Every robot holds at
most one slot. Its bid for a task is its experience there: the units it has delivered for
that task (``work``), plus ``stickiness`` for the task it already holds, with the robot id
as the final tie-break (higher wins), so every robot can compute any robot's bid from the
gossip table alone and all robots agree on who outbids whom.

Rounds alternate the two CBAA phases on each robot's own view, which the same radio (loss,
range, one packet per step) spreads as DAITA's gossip does:

- consensus: a robot holding task t that is not among the ``ceil(d_t)`` highest bidders
  holding t (as far as it knows) is outbid and releases its slot;
- auction: a free robot bids for the task where it can win a slot: one with a slot nobody
  holds, or where its bid beats the lowest winning bid; it takes the one with the most free
  slots (then its highest bid).

Scoring by distance to the task's area would need positions in the gossip; experience is
what the table already carries, and it favours specialists, which also cuts task switches.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from aita_allocators.core.gossip import Belief, TaskGossipAllocator, TaskState
from aita_allocators.core.gossip_table import GossipTable
from aita_allocators.core.interface import Observation
from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import N_TASKS, NO_TASK, is_working


@dataclass(frozen=True)
class CbaaParams:
    """How often robots bid, and how much a held slot is worth to its holder."""

    # Steps between two auction rounds of a robot (consensus needs gossip to spread).
    round_period: int
    # Bonus (in delivered units) a robot adds to its bid for the task it holds.
    stickiness: float
    # What a packet carries: the sender's whole table (table) or only its own status.
    gossip: Literal["table", "own_status"]

    def validate(self, prefix: str) -> None:
        require(self.round_period >= 1, sub(prefix, "round_period"), "must be >= 1 step")
        require(self.stickiness >= 0, sub(prefix, "stickiness"), "must be >= 0")


def bids(work: np.ndarray, holding: np.ndarray, roster: int, stickiness: float) -> np.ndarray:
    """[..., N, T] bid of every robot for every task: delivered units there, the holder's
    stickiness, and a tie-break that prefers higher ids (unique per robot)."""
    ids = np.arange(roster)
    held = (holding[..., None] == np.arange(N_TASKS)) & (holding[..., None] >= 0)
    return work.astype(np.float64) + stickiness * held + ids[:, None] / (roster + 1.0) * 1e-3


class Cbaa(TaskGossipAllocator[CbaaParams]):
    """Consensus-based auction on units of demand: the task held is the slot held."""

    name = "cbaa"
    Params = CbaaParams

    def round_period(self) -> int:
        """Consensus needs gossip to spread between two rounds."""
        return self.params.round_period

    def act(self, state: TaskState, obs: Observation, belief: Belief, free: np.ndarray) -> TaskState:
        """On round steps the free robots run consensus then auction (the state in place)."""
        if free.any():
            state.task = np.where(free, self._auction(state.memory, belief, obs), state.task).astype(np.int8)
        return state

    def _auction(self, memory: GossipTable, belief: Belief, obs: Observation) -> np.ndarray:
        """Each hosted robot's slot after one consensus + auction round on its own view."""
        params = self.params
        n = self.context.roster
        batch = np.arange(obs.robot_ids.shape[0])
        me = obs.robot_ids
        slots = np.ceil(np.maximum(belief.demand, 0.0) - 1e-9)  # [B, T]
        counted = belief.counted()
        holding = np.where(counted & is_working(memory.state), memory.task, NO_TASK)  # [B, N]
        bid = bids(memory.work, holding, n, params.stickiness)  # [B, N, T]
        holds = holding[..., None] == np.arange(N_TASKS)  # [B, N, T]
        my_bid = bid[batch, me]  # [B, T]
        my_task = holding[batch, me]
        # Consensus: how many holders of each task outbid me there.
        others = holds.copy()
        others[batch, me] = False
        better = (others & (bid > my_bid[:, None, :])).sum(axis=1)  # [B, T]
        holders = others.sum(axis=1)  # [B, T]
        keeps = (my_task >= 0) & (better[batch, np.clip(my_task, 0, None)] < slots[batch, np.clip(my_task, 0, None)])
        # Auction: the tasks where I would win a slot (a free one, or by beating the lowest winner).
        winnable = (holders < slots) | (better < slots)
        free_slots = slots - holders
        score = np.where(winnable, free_slots * 1e6 + my_bid, -np.inf)
        choice = np.argmax(score, axis=1)
        bidding = np.isfinite(score[batch, choice])
        return np.where(keeps, my_task, np.where(bidding, choice, NO_TASK)).astype(np.int8)
