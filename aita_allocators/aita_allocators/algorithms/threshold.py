"""Response threshold (Bonabeau, Theraulaz and Deneubourg 1996) on the shared belief.

An idle robot considers one task at random and engages with probability
``s^2 / (s^2 + theta^2)``, the stimulus ``s`` being its believed deficit of that task; a
working robot quits with probability ``p_quit`` per step. Thresholds are fixed, or
reinforced: lowered by ``learn`` on the task worked, raised by ``forget`` on the others,
clipped to ``[theta_min, theta_max]``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numba as nb
import numpy as np

from aita_allocators.core.gossip import Belief, GossipAllocator, task_labels
from aita_allocators.core.gossip_table import GossipTable, _note_self, _refresh, _supply
from aita_allocators.core.interface import Decision, Observation
from aita_allocators.core.random import Stream, uniform_block
from aita_allocators.core.simple_states import compiled_state_of, decision_for
from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import FIRST_WORKING_STATE, N_TASKS, NO_TASK


@dataclass(frozen=True)
class ThresholdParams:
    """Thresholds and their learning."""

    thresholds: Literal["fixed", "reinforced"]
    theta_initial: float
    theta_min: float
    theta_max: float
    learn: float
    forget: float
    p_quit: float
    # What a packet carries: the sender's whole table (table) or only its own status.
    gossip: Literal["table", "own_status"]

    def validate(self, prefix: str) -> None:
        require(0 <= self.theta_min <= self.theta_initial <= self.theta_max, sub(prefix, "theta_initial"),
                "must satisfy theta_min <= theta_initial <= theta_max")
        require(0.0 <= self.p_quit <= 1.0, sub(prefix, "p_quit"), "must be a probability in [0, 1]")


@dataclass
class ThresholdState:
    """Current task, per-task thresholds, memory."""

    task: np.ndarray
    theta: np.ndarray  # [B, 3]
    memory: GossipTable


class ResponseThreshold(GossipAllocator[ThresholdState, ThresholdParams]):
    """Response-threshold task allocation."""

    name = "threshold"
    Params = ThresholdParams

    def initial_state(self, robot_ids: np.ndarray) -> ThresholdState:
        """Idle, every threshold at its initial value."""
        ids = np.asarray(robot_ids, np.int64)
        return ThresholdState(np.full(ids.shape[0], NO_TASK, np.int8),
                              np.full((ids.shape[0], N_TASKS), self.params.theta_initial),
                              self.new_table(ids))

    def step(self, state: ThresholdState, obs: Observation) -> tuple[ThresholdState, Decision]:
        """The template's step (:class:`GossipAllocator`), in one compiled call with whole tables
        (:func:`_whole_table_step`: a robot node's step of a dozen calls cost ~19 us)."""
        if type(state.memory) is not GossipTable:
            return super().step(state, obs)
        p, table = self.params, state.memory
        task, theta, labelled, believed = _whole_table_step(
            *table.kernel_inputs(obs.inbox, obs.step, obs.work_done, self.context.demand),
            self.context.gone_after, np.asarray(self.free(obs), np.bool_), state.task,
            state.theta, np.asarray(obs.robot_ids, np.int64), self.rng.seed_key, p.p_quit, p.thresholds == "reinforced",
            p.learn, p.forget, p.theta_min, p.theta_max)
        return ThresholdState(task, theta, table), decision_for(task, believed, labelled)

    def labels(self, state: ThresholdState) -> tuple[np.ndarray, np.ndarray]:
        """The task held; working robots are CORE_WORKERs."""
        return task_labels(state.task)

    def act(self, state: ThresholdState, obs: Observation, belief: Belief, free: np.ndarray) -> ThresholdState:
        """Engage or quit by threshold; learn thresholds if reinforced."""
        p = self.params
        deficit = np.asarray(belief.deficit(), np.float64)
        task, theta = _drawn_act(self.rng.seed_key, np.asarray(obs.robot_ids, np.int64), int(obs.step), state.task,
                                 state.theta, deficit, np.asarray(free, np.bool_), p.p_quit,
                                 p.thresholds == "reinforced", p.learn, p.forget, p.theta_min, p.theta_max)
        return ThresholdState(task, theta, state.memory)


_STREAM_TASK, _STREAM_ENGAGE, _STREAM_QUIT = (int(s) for s in (Stream.THRESHOLD_TASK, Stream.THRESHOLD_ENGAGE,
                                                               Stream.THRESHOLD_QUIT))


@nb.njit(cache=True)
def _drawn_act(seed_key: np.uint64, robots: np.ndarray, step: int, task: np.ndarray, theta: np.ndarray,
               deficit: np.ndarray, free: np.ndarray, p_quit: float, reinforced: bool, learn: float, forget: float,
               theta_min: float, theta_max: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_act` with its keyed draws made here (``CounterRandom``'s, the considered task
    ``CounterRandom.integers``' truncation): three draw calls from Python cost a robot node
    more than the round."""
    u_task = uniform_block(seed_key, _STREAM_TASK, robots, step, 1, 0)[:, 0]
    considered = np.minimum((u_task * N_TASKS).astype(np.int64), N_TASKS - 1)
    u_engage = uniform_block(seed_key, _STREAM_ENGAGE, robots, step, 1, 0)[:, 0]
    u_quit = uniform_block(seed_key, _STREAM_QUIT, robots, step, 1, 0)[:, 0]
    return _act(task, theta, deficit, free, considered, u_engage, u_quit, p_quit, reinforced, learn, forget,
                theta_min, theta_max)


@nb.njit(cache=True)
def _act(task: np.ndarray, theta: np.ndarray, deficit: np.ndarray, free: np.ndarray, considered: np.ndarray,
         u_engage: np.ndarray, u_quit: np.ndarray, p_quit: float, reinforced: bool, learn: float, forget: float,
         theta_min: float, theta_max: float) -> tuple[np.ndarray, np.ndarray]:
    """One round of the batch, robot by robot (compiled: a ROS robot node runs a batch of one).
    An idle robot engages in the considered task with probability s^2 / (s^2 + theta^2)."""
    new_task = task.copy()
    new_theta = theta.copy()
    for b in range(task.shape[0]):
        t = considered[b]
        s = max(deficit[b, t], 0.0)
        th = theta[b, t]
        denominator = s * s + th * th
        p_engage = s * s / denominator if denominator > 0 else 0.0
        if free[b] and task[b] < 0 and u_engage[b] < p_engage:
            new_task[b] = t
        elif free[b] and task[b] >= 0 and u_quit[b] < p_quit:
            new_task[b] = NO_TASK
        if reinforced:
            for k in range(theta.shape[1]):
                value = theta[b, k] - learn if new_task[b] == k else theta[b, k] + forget
                new_theta[b, k] = min(max(value, theta_min), theta_max)
    return new_task, new_theta


@nb.njit(cache=True)
def _whole_table_step(packet: np.ndarray, p_task: np.ndarray, p_state: np.ndarray, p_work: np.ndarray,
                      p_heard: np.ndarray, table_ids: np.ndarray, step: int, work: np.ndarray, t_task: np.ndarray,
                      t_state: np.ndarray, t_work: np.ndarray, t_heard: np.ndarray, initial_0: float,
                      initial_1: float, initial_2: float, grown: float, gone_after: int, free: np.ndarray,
                      task: np.ndarray, theta: np.ndarray, robots: np.ndarray, seed_key: np.uint64, p_quit: float,
                      reinforced: bool, learn: float, forget: float, theta_min: float, theta_max: float
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:meth:`GossipAllocator.step` of response threshold with whole tables, as one call: merge
    the packets, note oneself with the task held, believe the demand, act on the believed
    deficits (demand minus supply), note oneself with the new task. Returns the new tasks,
    thresholds, their AITA labels and the believed demand; the template's kernels in its order."""
    demand = _refresh(packet, p_task, p_state, p_work, p_heard, table_ids, step, task, compiled_state_of(task), work,
                      t_task, t_state, t_work, t_heard, initial_0, initial_1, initial_2, grown)
    supply = _supply(t_task, t_state, t_heard, step, gone_after, N_TASKS, FIRST_WORKING_STATE)
    new_task, new_theta = _drawn_act(seed_key, robots, step, task, theta, demand - supply, free, p_quit, reinforced,
                                     learn, forget, theta_min, theta_max)
    labelled = compiled_state_of(new_task)
    _note_self(table_ids, step, new_task, labelled, work, t_task, t_state, t_work, t_heard)
    return new_task, new_theta, labelled, demand
