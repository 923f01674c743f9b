"""What a robot remembers of the swarm (DAITA, and the baselines that share its radio):
for every robot of the roster its last known task, state, cumulative work and when it was
last heard of first-hand. Batched: ``[B, N]`` arrays for B hosted robots and a roster of N.

Merging keeps the fresher entry per robot, and work counters are cumulative, so hearing
the same news twice, or out of order, never counts work twice.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aita_allocators.core.demand import DemandParams, demand_from_work
from aita_allocators.core.interface import Inbox, Packets
from aita_allocators.core.vocabulary import N_TASKS, NO_TASK, State, is_working


@dataclass
class Memory:
    """The hosted robots' tables. Row ``b`` belongs to robot ``robot_ids[b]``."""

    robot_ids: np.ndarray  # int [B]
    task: np.ndarray  # int8 [B, N]
    state: np.ndarray  # int8 [B, N]
    work: np.ndarray  # uint32 [B, N, 3]
    heard: np.ndarray  # int64 [B, N], -1 = never heard of

    @classmethod
    def initial(cls, robot_ids: np.ndarray, roster: int) -> "Memory":
        """Knowing nobody yet."""
        batch = robot_ids.shape[0]
        return cls(robot_ids=np.asarray(robot_ids, np.int64),
                   task=np.full((batch, roster), NO_TASK, np.int8),
                   state=np.full((batch, roster), State.RESTING, np.int8),
                   work=np.zeros((batch, roster, N_TASKS), np.uint32),
                   heard=np.full((batch, roster), -1, np.int64))

    def copy(self) -> "Memory":
        """A deep copy."""
        return Memory(self.robot_ids.copy(), self.task.copy(), self.state.copy(), self.work.copy(),
                      self.heard.copy())

    def merge(self, inbox: Inbox) -> None:
        """Fold each robot's delivered packet (if any) into its table, in place."""
        rows = np.flatnonzero(inbox.packet >= 0)
        if rows.size == 0:
            return
        src = inbox.packet[rows]
        packets = inbox.packets
        # Read everything before writing anything: the packets may be views of this very
        # memory (the in-process engine broadcasts its tables without copying them).
        fresher = packets.heard[src] > self.heard[rows]
        task = np.where(fresher, packets.task[src], self.task[rows])
        state = np.where(fresher, packets.state[src], self.state[rows])
        heard = np.where(fresher, packets.heard[src], self.heard[rows])
        # Counters only grow: the larger one is the newer one, whatever arrived first.
        work = np.maximum(self.work[rows], packets.work[src])
        self.task[rows], self.state[rows], self.heard[rows], self.work[rows] = task, state, heard, work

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
        working = self.counted(step, gone_after) & is_working(self.state)
        return np.stack([(working & (self.task == t)).sum(axis=1) for t in range(N_TASKS)], axis=1)

    def demand(self, step: int, params: DemandParams) -> np.ndarray:
        """[B, 3]: believed demand, from every known robot's work (gone robots' work counts:
        it was done)."""
        return demand_from_work(params, step, self.work.sum(axis=1, dtype=np.int64))

    def packets(self, data: np.ndarray | None = None) -> Packets:
        """The tables as broadcasts (views, not copies: send them before the next step)."""
        batch = self.robot_ids.shape[0]
        return Packets(sender=self.robot_ids, task=self.task, state=self.state, work=self.work,
                       heard=self.heard, data=np.zeros((batch, 0)) if data is None else data)
