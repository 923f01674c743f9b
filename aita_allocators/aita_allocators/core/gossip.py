"""The step every gossip allocator shares, written once (GTA, CBAA, PSI, response threshold
and DAITA fill in its hooks).

A gossip allocator keeps, per robot, a :class:`GossipTable` of the swarm, refreshed by the
one packet the radio delivers each step. Its step is always: hear (read what the packet
says beyond the table), merge the packet, note oneself with the task held so far, believe
(demand now; supply and the counted robots on request), act on the robots that are free
(not carrying, in the arena, and on a round step), note oneself with the new task, decide.
Noting oneself before believing and again before broadcasting is what makes a robot's own
news first-hand in its own belief and in every packet it sends.
"""
from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass, field
from typing import Literal, Protocol, TypeVar

import numpy as np

from aita_allocators.core.gossip_table import GossipTable
from aita_allocators.core.interface import Allocator, Decision, Inbox, Observation, OwnStatus, Packets
from aita_allocators.core.own_status_table import new_table
from aita_allocators.core.simple_states import decision_for, state_of
from aita_allocators.core.vocabulary import NO_TASK


class HasTable(Protocol):
    """A gossip allocator's state: anything with the hosted robots' gossip table."""

    memory: GossipTable


class GossipParams(Protocol):
    """A gossip allocator's parameters: at least what its packets carry."""

    @property
    def gossip(self) -> Literal["table", "own_status"]:
        """``table``: the sender's whole table; ``own_status``: its own entry only."""


GS = TypeVar("GS", bound=HasTable)
P = TypeVar("P", bound=GossipParams)


@dataclass
class Belief:
    """What each hosted robot believes this step, from its table: the demand, and on request
    the supply and which robots still count (each a pass over the table, so computed once
    and only by allocators that use them)."""

    table: GossipTable
    step: int
    gone_after: int
    demand: np.ndarray  # float64 [B, 3]
    _supply: np.ndarray | None = field(default=None, repr=False)

    def supply(self) -> np.ndarray:
        """[B, 3]: believed robots working on each task."""
        if self._supply is None:
            self._supply = self.table.supply(self.step, self.gone_after)
        return self._supply

    def deficit(self) -> np.ndarray:
        """[B, 3]: believed demand minus believed supply."""
        return self.demand - self.supply()

    def counted(self) -> np.ndarray:
        """[B, N]: robots that still count as supply (heard of within ``gone_after`` steps)."""
        return self.table.counted(self.step, self.gone_after)


class GossipAllocator(Allocator[GS, P]):
    """The template step of the allocators that share DAITA's gossip."""

    def step(self, state: GS, obs: Observation) -> tuple[GS, Decision]:
        """One step of the batch (the table is updated in place: copying it every step would
        dominate the cost)."""
        self.hear(state, obs)
        table = state.memory
        inbox = self.accept(state, obs)
        task, aita_state = self.labels(state)  # of the allocator's state, not of the table
        demand = table.refresh(inbox, obs.step, task, aita_state, obs.work_done, self.context.demand)
        belief = Belief(table, obs.step, self.context.gone_after, demand)
        free = self.free(obs) & (obs.step % self.round_period() == 0)
        state = self.act(state, obs, belief, free)
        task, aita_state = self.labels(state)
        table.note_self(obs.step, task, aita_state, obs.work_done)
        return state, self.decide(state, belief, task, aita_state)

    def new_table(self, robot_ids: np.ndarray) -> GossipTable:
        """Knowing nobody: the whole-roster table, or (``gossip: own_status``) the one that
        keeps its sums as it goes (a step's cost then does not grow with the swarm)."""
        return new_table(robot_ids, self.context.roster, self.params.gossip, self.context.gone_after)

    def hear(self, state: GS, obs: Observation) -> None:
        """Read what this step's packets carry besides the table, before the merge changes it
        (the packets may be views of the very table being merged into). Default: nothing."""

    def accept(self, state: GS, obs: Observation) -> Inbox:
        """The packets merged into the table (default: every delivered one)."""
        return obs.inbox

    def free(self, obs: Observation) -> np.ndarray:
        """The robots that may act on a round step (default: in the arena, not carrying)."""
        return ~obs.carrying & obs.active

    def round_period(self) -> int:
        """Steps between two rounds of a robot (1: every step)."""
        return 1

    @abstractmethod
    def labels(self, state: GS) -> tuple[np.ndarray, np.ndarray]:
        """Each hosted robot's task and AITA state, as its own table entry records them."""

    @abstractmethod
    def act(self, state: GS, obs: Observation, belief: Belief, free: np.ndarray) -> GS:
        """The new state after the free robots act on their belief."""

    def decide(self, state: GS, belief: Belief, task: np.ndarray, aita_state: np.ndarray) -> Decision:
        """What the robots do, given the state's :meth:`labels` (default: the task, its AITA
        state derived)."""
        return decision_for(task, belief.demand, aita_state)

    def data(self, state: GS) -> np.ndarray | None:
        """Allocator-specific columns of each broadcast (default: none)."""
        return None

    def packets(self, state: GS) -> Packets | OwnStatus:
        """The whole table of each hosted robot (or its own entry), and its allocator-specific data."""
        return state.memory.packets(self.data(state))


def task_labels(task: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Labels of an allocator without AITA states: CORE_WORKER where a task is set."""
    return task, state_of(task)


@dataclass
class TaskState:
    """The state of a gossip allocator that only holds a task per robot (GTA, CBAA)."""

    task: np.ndarray  # int8 [B], NO_TASK when idle
    memory: GossipTable


class TaskGossipAllocator(GossipAllocator[TaskState, P]):
    """A gossip allocator whose state is a task per robot: idle and knowing nobody at first."""

    def initial_state(self, robot_ids: np.ndarray) -> TaskState:
        """Idle, knowing nobody."""
        ids = np.asarray(robot_ids, np.int64)
        return TaskState(np.full(ids.shape[0], NO_TASK, np.int8), self.new_table(ids))

    def labels(self, state: TaskState) -> tuple[np.ndarray, np.ndarray]:
        """The task held; working robots are CORE_WORKERs."""
        return task_labels(state.task)
