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

import numba as nb
import numpy as np

from aita_allocators.core.gossip import Belief, TaskGossipAllocator, TaskState
from aita_allocators.core.gossip_table import GossipTable, _note_self, _refresh
from aita_allocators.core.interface import Decision, Observation
from aita_allocators.core.simple_states import compiled_state_of, decision_for
from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import FIRST_WORKING_STATE, N_TASKS, NO_TASK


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


class Cbaa(TaskGossipAllocator[CbaaParams]):
    """Consensus-based auction on units of demand: the task held is the slot held."""

    name = "cbaa"
    Params = CbaaParams

    def round_period(self) -> int:
        """Consensus needs gossip to spread between two rounds."""
        return self.params.round_period

    def step(self, state: TaskState, obs: Observation) -> tuple[TaskState, Decision]:
        """The template's step (:class:`GossipAllocator`), in one compiled call with whole tables
        (:func:`_whole_table_step`)."""
        if type(state.memory) is not GossipTable:
            return super().step(state, obs)
        table = state.memory
        task, labelled, believed = _whole_table_step(
            *table.kernel_inputs(obs.inbox, obs.step, obs.work_done, self.context.demand),
            self.context.gone_after, obs.step % self.params.round_period == 0, np.asarray(self.free(obs), np.bool_),
            state.task, np.asarray(obs.robot_ids, np.int64), float(self.params.stickiness), self.context.roster)
        return TaskState(task, table), decision_for(task, believed, labelled)

    def act(self, state: TaskState, obs: Observation, belief: Belief, free: np.ndarray) -> TaskState:
        """On round steps the free robots run consensus then auction (the state in place)."""
        if free.any():
            state.task = np.where(free, self._auction(state.memory, belief, obs), state.task).astype(np.int8)
        return state

    def _auction(self, memory: GossipTable, belief: Belief, obs: Observation) -> np.ndarray:
        """Each hosted robot's slot after one consensus + auction round on its own view (one
        compiled pass over each row of the table: the array form made [B, N, 3] temporaries)."""
        return _round(np.asarray(obs.robot_ids, np.int64), np.asarray(belief.demand, np.float64), memory.task,
                      memory.state, memory.work, memory.heard, belief.step, belief.gone_after,
                      float(self.params.stickiness), self.context.roster, FIRST_WORKING_STATE)


@nb.njit(cache=True)
def _round(robot_ids: np.ndarray, demand: np.ndarray, task: np.ndarray, state: np.ndarray, work: np.ndarray,
           heard: np.ndarray, step: int, gone_after: int, stickiness: float, roster: int,
           working_from: int) -> np.ndarray:
    """Consensus then auction for each row b (robot ``robot_ids[b]``) on the robots its table
    counts as holding a task. A bid for task t: delivered units there, plus ``stickiness`` for
    the task held, plus ``id / (roster + 1) * 1e-3`` (unique per robot: higher ids win ties)."""
    out = np.full(robot_ids.shape[0], NO_TASK, np.int8)
    slots, my_bid, score = np.empty(N_TASKS), np.empty(N_TASKS), np.empty(N_TASKS)
    better, holders = np.zeros(N_TASKS, np.int64), np.zeros(N_TASKS, np.int64)
    for b in range(robot_ids.shape[0]):
        me = robot_ids[b]
        h = heard[b, me]
        counted = h >= 0 and step - h <= gone_after
        my_task = task[b, me] if counted and state[b, me] >= working_from else NO_TASK
        for t in range(N_TASKS):
            slots[t] = np.ceil(max(demand[b, t], 0.0) - 1e-9)
            held = stickiness if my_task == t and my_task >= 0 else 0.0
            my_bid[t] = (float(work[b, me, t]) + held) + me / (roster + 1.0) * 1e-3
            better[t] = holders[t] = 0
        # Consensus: how many holders of each task outbid me there.
        for j in range(task.shape[1]):
            hj = heard[b, j]
            if j == me or hj < 0 or step - hj > gone_after or state[b, j] < working_from or task[b, j] < 0:
                continue
            t = task[b, j]
            holders[t] += 1
            if (float(work[b, j, t]) + stickiness) + j / (roster + 1.0) * 1e-3 > my_bid[t]:
                better[t] += 1
        if my_task >= 0 and better[my_task] < slots[my_task]:
            out[b] = my_task
            continue
        # Auction: the tasks where I would win a slot (a free one, or by beating the lowest winner).
        for t in range(N_TASKS):
            winnable = holders[t] < slots[t] or better[t] < slots[t]
            score[t] = (slots[t] - holders[t]) * 1e6 + my_bid[t] if winnable else -np.inf
        choice = 0
        for t in range(1, N_TASKS):
            if score[t] > score[choice]:
                choice = t
        if np.isfinite(score[choice]):
            out[b] = choice
    return out


@nb.njit(cache=True)
def _whole_table_step(packet: np.ndarray, p_task: np.ndarray, p_state: np.ndarray, p_work: np.ndarray,
                      p_heard: np.ndarray, table_ids: np.ndarray, step: int, work: np.ndarray, t_task: np.ndarray,
                      t_state: np.ndarray, t_work: np.ndarray, t_heard: np.ndarray, initial_0: float,
                      initial_1: float, initial_2: float, grown: float, gone_after: int, round_step: bool,
                      free: np.ndarray, task: np.ndarray, robots: np.ndarray, stickiness: float, roster: int
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:meth:`GossipAllocator.step` of CBAA with whole tables, as one call: merge, note oneself
    with the task held, believe the demand; on a round step the free robots' :func:`_round`;
    note oneself with the new task. Returns the tasks, their AITA labels and the believed
    demand; the template's kernels in its order."""
    demand = _refresh(packet, p_task, p_state, p_work, p_heard, table_ids, step, task, compiled_state_of(task), work,
                      t_task, t_state, t_work, t_heard, initial_0, initial_1, initial_2, grown)
    new_task = task
    if round_step and free.any():
        won = _round(robots, demand, t_task, t_state, t_work, t_heard, step, gone_after, stickiness, roster,
                     FIRST_WORKING_STATE)
        new_task = task.copy()
        for b in range(task.shape[0]):
            if free[b]:
                new_task[b] = won[b]
    labelled = compiled_state_of(new_task)
    _note_self(table_ids, step, new_task, labelled, work, t_task, t_state, t_work, t_heard)
    return new_task, labelled, demand
