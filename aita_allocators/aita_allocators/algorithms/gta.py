"""GTA, greedy task allocation on the DAITA-style shared belief.

``herd`` (the thesis' system): every free robot takes the task of largest believed demand,
which sends the whole swarm to the same task. ``sequential``: the robots the belief counts
are assigned one by one, in id order, to the task of largest residual deficit, each
assignment using up one unit; robots left when no deficit remains stay idle.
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

    def step(self, state: TaskState, obs: Observation) -> tuple[TaskState, Decision]:
        """The template's step (:class:`GossipAllocator`); ``herd`` with whole tables in one
        compiled call (:func:`_herd_step`)."""
        if self.params.variant != "herd" or type(state.memory) is not GossipTable:
            return super().step(state, obs)
        table = state.memory
        task, labelled, believed = _herd_step(
            *table.kernel_inputs(obs.inbox, obs.step, obs.work_done, self.context.demand),
            np.asarray(self.free(obs), np.bool_), state.task, self.params.never_idle)
        return TaskState(task, table), decision_for(task, believed, labelled)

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


@nb.njit(cache=True)
def _herd_step(packet: np.ndarray, p_task: np.ndarray, p_state: np.ndarray, p_work: np.ndarray,
               p_heard: np.ndarray, table_ids: np.ndarray, step: int, work: np.ndarray, t_task: np.ndarray,
               t_state: np.ndarray, t_work: np.ndarray, t_heard: np.ndarray, initial_0: float,
               initial_1: float, initial_2: float, grown: float, free: np.ndarray, task: np.ndarray,
               never_idle: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:meth:`GossipAllocator.step` of GTA ``herd`` with whole tables, as one call: merge,
    note oneself, believe the demand, every free robot takes the most demanded task (the
    lowest on ties, as ``np.argmax``; none when nothing is demanded, unless ``never_idle``),
    note oneself with the new task. Returns the tasks, their AITA labels and the believed demand."""
    demand = _refresh(packet, p_task, p_state, p_work, p_heard, table_ids, step, task, compiled_state_of(task), work,
                      t_task, t_state, t_work, t_heard, initial_0, initial_1, initial_2, grown)
    new_task = task.copy()
    for b in range(task.shape[0]):
        if not free[b]:
            continue
        best = 0
        for t in range(1, demand.shape[1]):
            if demand[b, t] > demand[b, best]:
                best = t
        new_task[b] = best if never_idle or demand[b, best] > 0 else NO_TASK
    labelled = compiled_state_of(new_task)
    _note_self(table_ids, step, new_task, labelled, work, t_task, t_state, t_work, t_heard)
    return new_task, labelled, demand
