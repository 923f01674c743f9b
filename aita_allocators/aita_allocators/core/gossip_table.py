"""What a robot remembers of the swarm (DAITA, and the baselines that share its radio):
for every robot of the roster its last known task, state, cumulative work and when it was
last heard of first-hand. Batched: ``[B, N]`` arrays for B hosted robots and a roster of N.

Merging keeps the fresher entry per robot, and work counters are cumulative, so hearing
the same news twice, or out of order, never counts work twice.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from aita_allocators.core.demand import DemandParams, demand_from_work
from aita_allocators.core.interface import Inbox, Packets
from aita_allocators.core.vocabulary import FIRST_WORKING_STATE, N_TASKS, NO_TASK, State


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
        packets = inbox.packets
        # The packets may be views of this very memory (the in-process engine broadcasts its
        # tables without copying them): the kernel reads every packet before writing a row.
        _merge(np.asarray(inbox.packet, np.int64), packets.task, packets.state, packets.work, packets.heard,
               self.task, self.state, self.work, self.heard)

    def note_self(self, step: int, task: np.ndarray, state: np.ndarray, work: np.ndarray) -> None:
        """Each robot knows itself exactly and first-hand, now."""
        rows = np.arange(self.robot_ids.shape[0])
        self.task[rows, self.robot_ids] = task
        self.state[rows, self.robot_ids] = state
        self.work[rows, self.robot_ids] = work
        self.heard[rows, self.robot_ids] = step

    def counted(self, step: int, gone_after: int) -> np.ndarray:
        """[B, N]: robots that still count as supply (heard of within ``gone_after`` steps)."""
        return (self.heard >= 0) & (step - self.heard <= gone_after)

    def supply(self, step: int, gone_after: int) -> np.ndarray:
        """[B, 3]: believed robots working on each task."""
        return _supply(self.task, self.state, self.heard, step, gone_after, N_TASKS, FIRST_WORKING_STATE)

    def demand(self, step: int, params: DemandParams) -> np.ndarray:
        """[B, 3]: believed demand, from every known robot's work (gone robots' work counts:
        it was done)."""
        return demand_from_work(params, step, self.work.sum(axis=1, dtype=np.int64))

    def packets(self, data: np.ndarray | None = None) -> Packets:
        """The tables as broadcasts (views, not copies: send them before the next step)."""
        batch = self.robot_ids.shape[0]
        return Packets(sender=self.robot_ids, task=self.task, state=self.state, work=self.work,
                       heard=self.heard, data=np.zeros((batch, 0)) if data is None else data)


@nb.njit(cache=True)
def _merge(packet: np.ndarray, p_task: np.ndarray, p_state: np.ndarray, p_work: np.ndarray, p_heard: np.ndarray,
           task: np.ndarray, state: np.ndarray, work: np.ndarray, heard: np.ndarray) -> None:
    """Row b takes, per robot, the fresher of its entry and packet ``packet[b]``'s entry;
    work counters take the larger value (they only grow)."""
    rows = np.flatnonzero(packet >= 0)
    if rows.shape[0] == 0:
        return
    n = task.shape[1]
    # Snapshot the packets first: they may alias the rows being written.
    src = packet[rows]
    s_task, s_state, s_work, s_heard = p_task[src].copy(), p_state[src].copy(), p_work[src].copy(), p_heard[src].copy()
    for k in range(rows.shape[0]):
        b = rows[k]
        for j in range(n):
            if s_heard[k, j] > heard[b, j]:
                task[b, j], state[b, j], heard[b, j] = s_task[k, j], s_state[k, j], s_heard[k, j]
            for t in range(work.shape[2]):
                if s_work[k, j, t] > work[b, j, t]:
                    work[b, j, t] = s_work[k, j, t]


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
