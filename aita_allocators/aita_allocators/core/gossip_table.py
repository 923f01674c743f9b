"""What a robot remembers of the swarm (DAITA, and the baselines that share its radio):
for every robot of the roster its last known task, state, cumulative work and when it was
last heard of first-hand. Batched: ``[B, N]`` arrays for B hosted robots and a roster of N.

Merging keeps the fresher entry per robot, and work counters are cumulative, so hearing
the same news twice, or out of order, never counts work twice.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numba as nb
import numpy as np

from aita_allocators.core.demand import DemandParams, demand_of_totals, growth
from aita_allocators.core.interface import Inbox, OwnStatus, Packets, whole_tables
from aita_allocators.core.vocabulary import FIRST_WORKING_STATE, N_TASKS, NO_TASK, State


class KernelInputs(NamedTuple):
    """The first arguments of a compiled whole-table step, splatted into the call."""

    packet: np.ndarray  # int [B]: each hosted robot's delivered packet, -1 = none
    p_task: np.ndarray
    p_state: np.ndarray
    p_work: np.ndarray
    p_heard: np.ndarray
    robot_ids: np.ndarray
    step: int
    work: np.ndarray  # uint32 [B, 3]: the hosted robots' own work
    t_task: np.ndarray
    t_state: np.ndarray
    t_work: np.ndarray
    t_heard: np.ndarray
    initial_0: float
    initial_1: float
    initial_2: float
    grown: float


@dataclass
class GossipTable:
    """The hosted robots' tables. Row ``b`` belongs to robot ``robot_ids[b]``."""

    robot_ids: np.ndarray  # int [B]
    task: np.ndarray  # int8 [B, N]
    state: np.ndarray  # int8 [B, N]
    work: np.ndarray  # uint32 [B, N, 3]
    heard: np.ndarray  # int64 [B, N], -1 = never heard of

    @classmethod
    def initial(cls, robot_ids: np.ndarray, roster: int) -> GossipTable:
        """Knowing nobody yet."""
        batch = robot_ids.shape[0]
        return cls(robot_ids=np.asarray(robot_ids, np.int64),
                   task=np.full((batch, roster), NO_TASK, np.int8),
                   state=np.full((batch, roster), State.RESTING, np.int8),
                   work=np.zeros((batch, roster, N_TASKS), np.uint32),
                   heard=np.full((batch, roster), -1, np.int64))

    def copy(self) -> GossipTable:
        """A deep copy."""
        return GossipTable(self.robot_ids.copy(), self.task.copy(), self.state.copy(), self.work.copy(),
                      self.heard.copy())

    def merge(self, inbox: Inbox) -> None:
        """Fold each robot's delivered packet (if any) into its table, in place."""
        packets = whole_tables(inbox.packets, self.task.shape[1])
        # The packets may be views of this very memory (the in-process engine broadcasts its
        # tables without copying them): the kernel reads every packet before writing a row.
        _merge(np.asarray(inbox.packet, np.int64), packets.task, packets.state, packets.work, packets.heard,
               self.task, self.state, self.work, self.heard)

    def note_self(self, step: int, task: np.ndarray, state: np.ndarray, work: np.ndarray) -> None:
        """Each robot knows itself exactly and first-hand, now."""
        _note_self(self.robot_ids, step, np.asarray(task, np.int8), np.asarray(state, np.int8),
                   np.asarray(work, np.uint32), self.task, self.state, self.work, self.heard)

    def refresh(self, inbox: Inbox, step: int, task: np.ndarray, state: np.ndarray, work: np.ndarray,
                params: DemandParams) -> np.ndarray:
        """:meth:`merge`, then :meth:`note_self`, then :meth:`demand`, in one compiled call
        (each robot's step begins so; three calls cost a robot node more than the work)."""
        packets = whole_tables(inbox.packets, self.task.shape[1])
        return _refresh(np.asarray(inbox.packet, np.int64), packets.task, packets.state, packets.work, packets.heard,
                        self.robot_ids, step, np.asarray(task, np.int8), np.asarray(state, np.int8),
                        np.asarray(work, np.uint32), self.task, self.state, self.work, self.heard,
                        float(params.initial[0]), float(params.initial[1]), float(params.initial[2]),
                        growth(params, step))

    def kernel_inputs(self, inbox: Inbox, step: int, work: np.ndarray, params: DemandParams) -> KernelInputs:
        """The first arguments of a compiled whole-table step (DAITA's, threshold's): the
        delivered packets as whole tables, the table's own ids and arrays, the step, the hosted
        robots' work and the demand's initial values and growth, in that order."""
        packets = whole_tables(inbox.packets, self.task.shape[1])
        return KernelInputs(np.asarray(inbox.packet, np.int64), packets.task, packets.state, packets.work,
                            packets.heard, self.robot_ids, int(step), np.asarray(work, np.uint32), self.task,
                            self.state, self.work, self.heard, float(params.initial[0]),
                            float(params.initial[1]), float(params.initial[2]), growth(params, step))

    def counted(self, step: int, gone_after: int) -> np.ndarray:
        """[B, N]: robots that still count as supply (heard of within ``gone_after`` steps)."""
        return (self.heard >= 0) & (step - self.heard <= gone_after)

    def supply(self, step: int, gone_after: int) -> np.ndarray:
        """[B, 3]: believed robots working on each task."""
        return _supply(self.task, self.state, self.heard, step, gone_after, N_TASKS, FIRST_WORKING_STATE)

    def demand(self, step: int, params: DemandParams) -> np.ndarray:
        """[B, 3]: believed demand, from every known robot's work (gone robots' work counts:
        it was done)."""
        return _demand(self.work, float(params.initial[0]), float(params.initial[1]), float(params.initial[2]),
                       growth(params, step))

    def packets(self, data: np.ndarray | None = None) -> Packets | OwnStatus:
        """The tables as broadcasts (views, not copies: send them before the next step; an
        own-status table sends :class:`OwnStatus`)."""
        batch = self.robot_ids.shape[0]
        return Packets(sender=self.robot_ids, task=self.task, state=self.state, work=self.work,
                       heard=self.heard, data=np.zeros((batch, 0)) if data is None else data)


@nb.njit(cache=True)
def _merge(packet: np.ndarray, p_task: np.ndarray, p_state: np.ndarray, p_work: np.ndarray, p_heard: np.ndarray,
           task: np.ndarray, state: np.ndarray, work: np.ndarray, heard: np.ndarray) -> None:
    """Row b takes, per robot, the fresher of its entry and packet ``packet[b]``'s entry;
    work counters take the larger value (they only grow)."""
    # Snapshot the packets first (whole: four block copies are cheaper than gathering the
    # delivered rows): they may alias the rows being written.
    s_task, s_state, s_work, s_heard = p_task.copy(), p_state.copy(), p_work.copy(), p_heard.copy()
    n, tasks = task.shape[1], work.shape[2]
    for b in range(task.shape[0]):
        src = packet[b]
        if src < 0:
            continue
        # Selects, not branches: the loops compile to vector instructions.
        for j in range(n):
            take = s_heard[src, j] > heard[b, j]
            task[b, j] = s_task[src, j] if take else task[b, j]
            state[b, j] = s_state[src, j] if take else state[b, j]
            heard[b, j] = s_heard[src, j] if take else heard[b, j]
        mine, theirs = work[b].reshape(n * tasks), s_work[src].reshape(n * tasks)  # C-contiguous rows
        for q in range(n * tasks):
            mine[q] = max(mine[q], theirs[q])


@nb.njit(cache=True)
def _supply(task: np.ndarray, state: np.ndarray, heard: np.ndarray, step: int, gone_after: int, tasks: int,
            working_from: int) -> np.ndarray:
    out = np.zeros((task.shape[0], tasks), np.int64)
    for b in range(task.shape[0]):
        for j in range(task.shape[1]):
            h = heard[b, j]
            if h >= 0 and step - h <= gone_after and state[b, j] >= working_from and task[b, j] >= 0:
                out[b, task[b, j]] += 1
    return out


@nb.njit(cache=True)
def _note_self(robot_ids: np.ndarray, step: int, task: np.ndarray, state: np.ndarray, work: np.ndarray,
               t_task: np.ndarray, t_state: np.ndarray, t_work: np.ndarray, t_heard: np.ndarray) -> None:
    for b in range(robot_ids.shape[0]):
        j = robot_ids[b]
        t_task[b, j], t_state[b, j], t_heard[b, j] = task[b], state[b], step
        for t in range(t_work.shape[2]):
            t_work[b, j, t] = work[b, t]


@nb.njit(cache=True)
def _demand(work: np.ndarray, initial_0: float, initial_1: float, initial_2: float, grown: float) -> np.ndarray:
    """[B, 3]: :func:`~aita_allocators.core.demand.demand_from_work` of each table's work summed
    over the roster (int64 sums: no overflow), the same float operations in the same order."""
    out = np.empty((work.shape[0], N_TASKS))
    for b in range(work.shape[0]):
        # int64 sums (numba keeps int() of a uint32 unsigned: no int() here).
        w0 = w1 = w2 = np.int64(0)
        for j in range(work.shape[1]):
            w0 += np.int64(work[b, j, 0])
            w1 += np.int64(work[b, j, 1])
            w2 += np.int64(work[b, j, 2])
        out[b, 0], out[b, 1], out[b, 2] = demand_of_totals(initial_0, initial_1, initial_2, grown, float(w0),
                                                           float(w1), float(w2))
    return out


@nb.njit(cache=True)
def _refresh(packet: np.ndarray, p_task: np.ndarray, p_state: np.ndarray, p_work: np.ndarray, p_heard: np.ndarray,
             robot_ids: np.ndarray, step: int, task: np.ndarray, state: np.ndarray, work: np.ndarray,
             t_task: np.ndarray, t_state: np.ndarray, t_work: np.ndarray, t_heard: np.ndarray, initial_0: float,
             initial_1: float, initial_2: float, grown: float) -> np.ndarray:
    _merge(packet, p_task, p_state, p_work, p_heard, t_task, t_state, t_work, t_heard)
    _note_self(robot_ids, step, task, state, work, t_task, t_state, t_work, t_heard)
    return _demand(t_work, initial_0, initial_1, initial_2, grown)
