"""The one interface every allocator implements, and the data that crosses it.

An allocator hosts a batch of robots (one in a ROS robot node, all of them in the
in-process engine). Each step it turns (its state, the batch's :class:`Observation`) into
(its new state, a :class:`Decision`), and says what the batch broadcasts
(:class:`Packets`). Random draws come from the :class:`CounterRandom` given at construction,
keyed by robot and step, so a robot's run does not depend on which batch it is in.
Observations are plain arrays, never ROS messages.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, ClassVar, Generic, TypeVar

import numpy as np

from aita_allocators.core.demand import DemandParams
from aita_allocators.core.random import CounterRandom
from aita_allocators.core.vocabulary import N_TASKS


@dataclass
class Packets:
    """Broadcasts of a batch of senders: each sender's memory table (DAITA-style gossip) and
    its allocator-specific values. Row ``i`` is sender ``sender[i]``; the tables are indexed
    by robot id over the whole roster."""

    sender: np.ndarray  # int [P]
    task: np.ndarray  # int8 [P, N]
    state: np.ndarray  # int8 [P, N]
    work: np.ndarray  # uint32 [P, N, 3]
    heard: np.ndarray  # int64 [P, N], step at which each entry was heard first-hand, -1 never
    data: np.ndarray  # float64 [P, K], allocator-specific (PSI: age x)

    @classmethod
    def empty(cls, roster: int, data_width: int = 0) -> Packets:
        """No packets at all."""
        return cls.knowing_nobody(np.zeros(0, np.int64), roster, np.zeros((0, data_width)))

    @classmethod
    def knowing_nobody(cls, sender: np.ndarray, roster: int, data: np.ndarray) -> Packets:
        """One packet per sender whose table has heard of nobody (new arrays, to be filled in)."""
        p = sender.shape[0]
        return cls(sender=np.asarray(sender, np.int64).copy(), task=np.full((p, roster), -1, np.int8),
                   state=np.zeros((p, roster), np.int8), work=np.zeros((p, roster, N_TASKS), np.uint32),
                   heard=np.full((p, roster), -1, np.int64), data=np.array(data, np.float64))

    def __len__(self) -> int:
        return int(self.sender.shape[0])

    def row(self, i: int) -> Packets:
        """Row ``i`` alone, as views."""
        return Packets(sender=self.sender[i:i + 1], task=self.task[i:i + 1], state=self.state[i:i + 1],
                       work=self.work[i:i + 1], heard=self.heard[i:i + 1], data=self.data[i:i + 1])

    def copy(self) -> Packets:
        """A copy that later changes to the source (an allocator's table) do not reach."""
        return Packets(sender=self.sender.copy(), task=self.task.copy(), state=self.state.copy(),
                       work=self.work.copy(), heard=self.heard.copy(), data=self.data.copy())

    def rows_at(self, index: np.ndarray) -> Packets:
        """Rows ``index``, in that order (copies)."""
        return Packets(sender=self.sender[index], task=self.task[index], state=self.state[index],
                       work=self.work[index], heard=self.heard[index], data=self.data[index])


@dataclass
class OwnStatus:
    """Broadcasts that carry only each sender's own entry (``gossip: own_status``): the
    compact form of :class:`Packets` whose tables hold nothing but the sender's column, so
    that a packet costs the same in a swarm of 40 as of 10,000. Row ``i`` is sender
    ``sender[i]``'s task, state, cumulative work and the step it noted them."""

    sender: np.ndarray  # int [P]
    task: np.ndarray  # int8 [P]
    state: np.ndarray  # int8 [P]
    work: np.ndarray  # uint32 [P, 3]
    heard: np.ndarray  # int64 [P], -1 never
    data: np.ndarray  # float64 [P, K]

    @classmethod
    def of(cls, packets: Packets | OwnStatus) -> OwnStatus:
        """Each row's own entry (the sender's column of a whole-roster table; the rest of the
        table is dropped)."""
        if isinstance(packets, OwnStatus):
            return packets
        rows, sender = np.arange(len(packets)), np.asarray(packets.sender, np.int64)
        return cls(sender=sender, task=packets.task[rows, sender], state=packets.state[rows, sender],
                   work=packets.work[rows, sender], heard=packets.heard[rows, sender], data=packets.data)

    def tables(self, roster: int) -> Packets:
        """The whole-roster form: each row's table knows its sender only."""
        rows, sender = np.arange(len(self)), np.asarray(self.sender, np.int64)
        out = Packets.knowing_nobody(sender, roster, self.data)
        out.task[rows, sender], out.state[rows, sender] = self.task, self.state
        out.work[rows, sender], out.heard[rows, sender] = self.work, self.heard
        return out

    def __len__(self) -> int:
        return int(self.sender.shape[0])

    def copy(self) -> OwnStatus:
        """A copy that later changes to the source do not reach."""
        return self.rows_at(np.arange(len(self)))

    def rows_at(self, index: np.ndarray) -> OwnStatus:
        """Rows ``index``, in that order (copies)."""
        return OwnStatus(sender=self.sender[index], task=self.task[index], state=self.state[index],
                         work=self.work[index], heard=self.heard[index], data=self.data[index])


def whole_tables(packets: Packets | OwnStatus, roster: int) -> Packets:
    """Either form of broadcasts as whole-roster tables."""
    return packets.tables(roster) if isinstance(packets, OwnStatus) else packets


@dataclass
class Inbox:
    """What the radio delivered to each robot of a batch: at most one packet per robot."""

    packet: np.ndarray  # int [B], row in ``packets`` or -1 when nothing arrived
    packets: Packets | OwnStatus

    @classmethod
    def nothing(cls, robots: int, roster: int, data_width: int = 0) -> Inbox:
        """An inbox where nothing arrived."""
        return cls(packet=np.full(robots, -1, np.int64), packets=Packets.empty(roster, data_width))


@dataclass
class NestReply:
    """CAITA: the nest's answers to last step's reports, per robot of the batch."""

    delivered: np.ndarray  # bool [B]
    task: np.ndarray  # int8 [B]
    state: np.ndarray  # int8 [B]
    potential: np.ndarray  # int16 [B, 3]

    @classmethod
    def nothing(cls, robots: int) -> NestReply:
        """No reply arrived for anyone."""
        return cls(delivered=np.zeros(robots, bool), task=np.zeros(robots, np.int8),
                   state=np.zeros(robots, np.int8), potential=np.zeros((robots, N_TASKS), np.int16))


@dataclass
class Observation:
    """What each robot of a batch knows at the start of a step."""

    step: int
    robot_ids: np.ndarray  # int [B]
    carrying: np.ndarray  # bool [B]
    in_dump: np.ndarray  # bool [B], inside the dump ("home") area
    work_done: np.ndarray  # uint32 [B, 3], own cumulative deliveries per task
    inbox: Inbox
    reply: NestReply
    active: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))  # bool [B], in the arena

    def __post_init__(self) -> None:
        if self.active.shape[0] != self.robot_ids.shape[0]:
            self.active = np.ones(self.robot_ids.shape[0], bool)


@dataclass
class Decision:
    """What each robot of a batch does this step."""

    task: np.ndarray  # int8 [B], NO_TASK when idle
    state: np.ndarray  # int8 [B], AITA state (non-AITA allocators: CORE_WORKER working, RESTING idle)
    potential: np.ndarray  # int16 [B, 3], AITA potentials (zeros for others)
    go_home: np.ndarray  # bool [B], walk to the dump area (CAITA: to report)
    report: np.ndarray  # bool [B], CAITA: send a report to the nest now
    demand_belief: np.ndarray  # float64 [B, 3], NaN where the allocator has no belief

    def rows(self, index: np.ndarray) -> Decision:
        """The decisions of rows ``index``, in that order."""
        return Decision(task=self.task[index], state=self.state[index], potential=self.potential[index],
                        go_home=self.go_home[index], report=self.report[index],
                        demand_belief=self.demand_belief[index])


@dataclass(frozen=True)
class Context:
    """What every allocator of a run shares: the roster size, the demand schedule, how long
    silence means gone, and the run's one seeded generator."""

    roster: int
    demand: DemandParams
    gone_after: int
    rng: CounterRandom


S = TypeVar("S")
P = TypeVar("P")


class Allocator(ABC, Generic[S, P]):
    """Base class of every allocator, generic in its state ``S`` and its parameters ``P``.
    Subclasses set ``name`` (the config's word for them) and ``Params`` (their parameter
    dataclass ``P``, built from the config section ``name``)."""

    name: ClassVar[str]
    Params: ClassVar[type[Any]]
    #: Columns of allocator-specific data in each broadcast.
    data_width: ClassVar[int] = 0
    #: True for allocators that broadcast (and so use the radio) every step.
    broadcasts: ClassVar[bool] = True
    #: "module:Class" of the nest-side logic for allocators whose robots report to the nest
    #: (served by the nest node, or the in-process engine); None for the others.
    information_centre: ClassVar[str | None] = None

    def __init__(self, params: P, context: Context) -> None:
        self.params: P = params
        self.context = context
        self.rng = context.rng
        self._no_packets: Packets | None = None

    def no_packets(self) -> Packets:
        """What an allocator that does not talk broadcasts: one empty set of packets for the
        roster, made once and never written to (made every step, it cost a twentieth of a
        CAITA step)."""
        if self._no_packets is None:
            self._no_packets = Packets.empty(self.context.roster)
        return self._no_packets

    @abstractmethod
    def initial_state(self, robot_ids: np.ndarray) -> S:
        """The state of a batch of robots at step 0."""

    @abstractmethod
    def step(self, state: S, obs: Observation) -> tuple[S, Decision]:
        """One step for the batch: the new state and what the robots do."""

    @abstractmethod
    def packets(self, state: S) -> Packets | OwnStatus:
        """What the batch broadcasts after its step (empty for allocators that do not talk)."""
