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

import numpy as np

from aita_allocators.core.interface import Allocator, Decision, Observation, Packets
from aita_allocators.core.memory import Memory
from aita_allocators.core.simple_states import decision_for, state_of
from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import N_TASKS, NO_TASK, is_working


@dataclass(frozen=True)
class CbaaParams:
    """How often robots bid, and how much a held slot is worth to its holder."""

    # Steps between two auction rounds of a robot (consensus needs gossip to spread).
    round_period: int
    # Bonus (in delivered units) a robot adds to its bid for the task it holds.
    stickiness: float

    def validate(self, prefix: str) -> None:
        require(self.round_period >= 1, sub(prefix, "round_period"), "must be >= 1 step")
        require(self.stickiness >= 0, sub(prefix, "stickiness"), "must be >= 0")


@dataclass
class CbaaState:
    """The slot each robot holds (a task, or none) and its gossip memory."""

    task: np.ndarray  # int8 [B]
    memory: Memory


def bids(work: np.ndarray, holding: np.ndarray, roster: int, stickiness: float) -> np.ndarray:
    """[..., N, T] bid of every robot for every task: delivered units there, the holder's
    stickiness, and a tie-break that prefers higher ids (unique per robot)."""
    ids = np.arange(roster)
    held = (holding[..., None] == np.arange(N_TASKS)) & (holding[..., None] >= 0)
    return work.astype(np.float64) + stickiness * held + ids[:, None] / (roster + 1.0) * 1e-3


class Cbaa(Allocator[CbaaState]):
    """Consensus-based auction on units of demand."""

    name = "cbaa"
    Params = CbaaParams

    def initial_state(self, robot_ids: np.ndarray) -> CbaaState:
        """Holding nothing, knowing nobody."""
        ids = np.asarray(robot_ids, np.int64)
        return CbaaState(np.full(ids.shape[0], NO_TASK, np.int8), Memory.initial(ids, self.context.roster))

    def step(self, state: CbaaState, obs: Observation) -> tuple[CbaaState, Decision]:
        """Merge the packet heard; on round steps run consensus then auction (in place)."""
        params: CbaaParams = self.params  # type: ignore[assignment]
        memory = state.memory
        memory.merge(obs.inbox)
        memory.note_self(obs.step, state.task, state_of(state.task), obs.work_done)
        demand = memory.demand(obs.step, self.context.demand)
        free = ~obs.carrying & obs.active & (obs.step % params.round_period == 0)
        task = state.task.copy()
        if free.any():
            task = np.where(free, self._auction(memory, demand, obs), task).astype(np.int8)
        memory.note_self(obs.step, task, state_of(task), obs.work_done)
        state.task = task
        return state, decision_for(task, demand)

    def _auction(self, memory: Memory, demand: np.ndarray, obs: Observation) -> np.ndarray:
        """Each hosted robot's slot after one consensus + auction round on its own view."""
        params: CbaaParams = self.params  # type: ignore[assignment]
        n = self.context.roster
        batch = np.arange(obs.robot_ids.shape[0])
        me = obs.robot_ids
        slots = np.ceil(np.maximum(demand, 0.0) - 1e-9)  # [B, T]
        counted = memory.counted(obs.step, self.context.gone_after)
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

    def packets(self, state: CbaaState) -> Packets:
        """The whole memory (claims and work) of each hosted robot."""
        return state.memory.packets()
