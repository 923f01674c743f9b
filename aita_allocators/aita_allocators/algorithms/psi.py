"""PSI: improved partitioning social inhibition (Zahadat and Schmickl, Adaptive Behavior 2016).

Each robot has an "age" ``x`` in ``[x_min, x_max]``, cut into one equal interval per task;
its task is the interval holding ``x``. It remembers the nearest neighbour values below and
above (``x_low``, ``x_high``). A neighbour's value from another task is first mapped across
the boundary between the two intervals, its distance scaled by demand(neighbour's task) /
demand(own task), so a neighbour in a more demanded task looks farther away. Each step the
robot moves ``delta`` away from the nearer bound (a gap reaching ``x_min``/``x_max`` counts
double; equal gaps: a random move in [-delta, delta]), and the bounds relax by ``phi``
(forgetting). Robots thus spread so that each task gets a share of the swarm proportional to
its demand. Demands are mapped to 1..``demand_levels`` as the thesis did:
``ceil(d / max(d) * levels)``, and 1 where d <= 1. A carrying robot neither moves nor switches,
unless ``moves_while_carrying`` (the thesis' program: its age moves on, and the task it lands
in is taken after the drop). ``start: forager`` starts every robot at the same age and bounds
(the thesis: x = 2 between 1 and 511, a forager) instead of uniformly spread ages.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numba as nb
import numpy as np

from aita_allocators.core.gossip import Belief, GossipAllocator, task_labels
from aita_allocators.core.gossip_table import GossipTable, _note_self, _refresh
from aita_allocators.core.interface import Decision, Observation, OwnStatus, whole_tables
from aita_allocators.core.random import Stream, uniform_block
from aita_allocators.core.simple_states import compiled_state_of, decision_for
from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import N_TASKS


@dataclass(frozen=True)
class PsiPreset:
    """One set of PSI constants."""

    delta: float
    phi: float
    x_min: float
    x_max: float

    def validate(self, prefix: str) -> None:
        require(self.x_max > self.x_min, sub(prefix, "x_max"), "must be > x_min")
        require(self.delta > 0, sub(prefix, "delta"), "must be > 0")
        require(self.phi >= 0, sub(prefix, "phi"), "must be >= 0")


@dataclass(frozen=True)
class PsiParams:
    """Which preset runs, both presets, and the demand mapping."""

    preset: Literal["author", "thesis"]
    author: PsiPreset
    thesis: PsiPreset
    demand_levels: int
    # uniform: ages spread uniformly over the range; forager: every robot at start_x between
    # start_low and start_high (the thesis' program: 2, 1 and 511).
    start: Literal["uniform", "forager"]
    start_x: float
    start_low: float
    start_high: float
    moves_while_carrying: bool
    # What a packet carries: the sender's whole table (table) or only its own status.
    gossip: Literal["table", "own_status"]

    def validate(self, prefix: str) -> None:
        require(self.demand_levels >= 1, sub(prefix, "demand_levels"), "must be >= 1")
        c = self.constants
        require(c.x_min <= self.start_low <= self.start_x <= self.start_high <= c.x_max, sub(prefix, "start_x"),
                f"need x_min <= start_low <= start_x <= start_high <= x_max ({c.x_min} .. {c.x_max})")

    @property
    def constants(self) -> PsiPreset:
        """The preset in use."""
        return self.author if self.preset == "author" else self.thesis


def psi_demand(demand: np.ndarray, levels: int) -> np.ndarray:
    """Map demands ``[..., T]`` to 1..levels: ceil(d / max(d) * levels), 1 where d <= 1."""
    top = demand.max(axis=-1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        scaled = np.ceil(np.where(top > 0, demand / top, 0.0) * levels)
    return np.where(demand <= 1, 1.0, np.clip(scaled, 1, levels))


def map_neighbour(x_other: np.ndarray, task_own: np.ndarray, task_other: np.ndarray,
                  weights: np.ndarray, c: PsiPreset) -> np.ndarray:
    """Where a neighbour's value lands in the robot's own frame: unchanged inside its own
    interval; beyond its interval, distances scaled by demand(task) / demand(own task)."""
    width = (c.x_max - c.x_min) / N_TASKS
    rows = np.arange(x_other.shape[0])
    w_own = weights[rows, task_own]
    # Scaled width of every interval, as seen from the robot's own task.
    scaled = width * weights / w_own[:, None]
    lo_own = c.x_min + task_own * width
    hi_own = lo_own + width
    lo_other = c.x_min + task_other * width
    hi_other = lo_other + width
    between_up = np.zeros_like(x_other)
    between_down = np.zeros_like(x_other)
    for t in range(N_TASKS):
        between_up += np.where((t > task_own) & (t < task_other), scaled[:, t], 0.0)
        between_down += np.where((t < task_own) & (t > task_other), scaled[:, t], 0.0)
    ratio = weights[rows, task_other] / w_own
    above = hi_own + between_up + (x_other - lo_other) * ratio
    below = lo_own - between_down - (hi_other - x_other) * ratio
    return np.where(task_other > task_own, above, np.where(task_other < task_own, below, x_other))


@dataclass
class PsiState:
    """Age, neighbour bounds, and the shared-belief memory (for the demands)."""

    x: np.ndarray
    x_low: np.ndarray
    x_high: np.ndarray
    memory: GossipTable
    # This step's packets, read before the merge: each sender's age and task.
    x_heard: np.ndarray = field(default_factory=lambda: np.zeros(0))
    task_heard: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    # The interval of each age, worked out once per state (a step asks for it three times;
    # a round makes a new state, it never changes the ages of one).
    task: np.ndarray | None = None


class Psi(GossipAllocator[PsiState, PsiParams]):
    """Partitioning social inhibition."""

    name = "psi"
    Params = PsiParams
    data_width = 1

    @property
    def _c(self) -> PsiPreset:
        return self.params.constants

    def task_of(self, x: np.ndarray) -> np.ndarray:
        """The interval (task) holding each age."""
        c = self._c
        return _tasks_of(np.asarray(x, np.float64), c.x_min, c.x_max)

    def initial_state(self, robot_ids: np.ndarray) -> PsiState:
        """Ages uniform over the range (keyed by robot), bounds open."""
        ids = np.asarray(robot_ids, np.int64)
        c, p = self._c, self.params
        batch = ids.shape[0]
        if p.start == "forager":
            return PsiState(np.full(batch, p.start_x), np.full(batch, p.start_low), np.full(batch, p.start_high),
                            self.new_table(ids))
        x = c.x_min + (c.x_max - c.x_min) * self.rng.uniform(Stream.PSI_INIT, ids, 0)[:, 0]
        return PsiState(x, np.full(batch, c.x_min), np.full(batch, c.x_max),
                        self.new_table(ids))

    def step(self, state: PsiState, obs: Observation) -> tuple[PsiState, Decision]:
        """The template's step (:class:`GossipAllocator`), in one compiled call with whole tables
        (:func:`_whole_table_step`: the template's dozen calls cost a robot node's batch of one
        more than the work)."""
        if type(state.memory) is not GossipTable:
            return super().step(state, obs)
        c, table = self._c, state.memory
        packets = whole_tables(obs.inbox.packets, self.context.roster)
        x, x_low, x_high, task, labelled, believed = _whole_table_step(
            *table.kernel_inputs(obs.inbox, obs.step, obs.work_done, self.context.demand),
            np.asarray(packets.data, np.float64), np.asarray(packets.sender, np.int64),
            np.asarray(self.free(obs), np.bool_), state.x, state.x_low, state.x_high,
            np.asarray(obs.robot_ids, np.int64), self.rng.seed_key, self.params.demand_levels, c.x_min, c.x_max,
            c.delta, c.phi)
        return PsiState(x, x_low, x_high, table, task=task), decision_for(task, believed, labelled)

    def free(self, obs: Observation) -> np.ndarray:
        """Carriers move their age too with ``moves_while_carrying``."""
        return obs.active if self.params.moves_while_carrying else ~obs.carrying & obs.active

    def hear(self, state: PsiState, obs: Observation) -> None:
        """The neighbours' ages and tasks, read before the merge (the packets may be views of
        the table being merged into)."""
        packets = obs.inbox.packets
        src = obs.inbox.packet[obs.inbox.packet >= 0]
        state.x_heard = packets.data[src, 0].copy()
        told = packets.task[src] if isinstance(packets, OwnStatus) else packets.task[src, packets.sender[src]]
        state.task_heard = told.astype(np.int64)

    def labels(self, state: PsiState) -> tuple[np.ndarray, np.ndarray]:
        """The task is the interval of the age."""
        if state.task is None:
            state.task = self.task_of(state.x)
        return task_labels(state.task)

    def act(self, state: PsiState, obs: Observation, belief: Belief, free: np.ndarray) -> PsiState:
        """Tighten the bounds on what was heard, move, forget; the task follows the age."""
        c = self._c
        x, x_low, x_high = _drawn_act(self.rng.seed_key, np.asarray(obs.robot_ids, np.int64), int(obs.step), state.x,
                                      state.x_low, state.x_high, np.asarray(free, np.bool_),
                                      np.asarray(obs.inbox.packet >= 0, np.bool_), state.x_heard,
                                      np.asarray(state.task_heard, np.int64), np.asarray(belief.demand, np.float64),
                                      self.params.demand_levels, c.x_min, c.x_max, c.delta, c.phi)
        return PsiState(x, x_low, x_high, state.memory)

    def data(self, state: PsiState) -> np.ndarray:
        """Each robot's age."""
        return state.x[:, None]


# ------------------------------------------------------------------ compiled rounds
# Scalar loops, one robot at a time: a ROS robot node runs a batch of one, where array
# expressions cost their call overhead each. Every float operation is the one the array form
# (psi_demand, map_neighbour) does, in the same order, so results are bit-identical.


@nb.njit(cache=True, inline="always")
def _floor_divide(a: float, b: float) -> float:
    """``a // b`` for floats exactly as numpy computes it (npy_divmod)."""
    mod = np.fmod(a, b)
    div = (a - mod) / b
    if mod != 0.0 and ((b < 0) != (mod < 0)):
        div -= 1.0
    if div != 0.0:
        floor = math.floor(div)
        if div - floor > 0.5:
            floor += 1.0
        return floor
    return math.copysign(0.0, a / b)


@nb.njit(cache=True, inline="always")
def _task_at(x: float, x_min: float, width: float) -> int:
    return min(max(int(_floor_divide(x - x_min, width)), 0), N_TASKS - 1)


@nb.njit(cache=True)
def _tasks_of(x: np.ndarray, x_min: float, x_max: float) -> np.ndarray:
    width = (x_max - x_min) / N_TASKS
    out = np.empty(x.shape[0], np.int8)
    for b in range(x.shape[0]):
        out[b] = _task_at(x[b], x_min, width)
    return out


@nb.njit(cache=True)
def _act(x: np.ndarray, x_low: np.ndarray, x_high: np.ndarray, free: np.ndarray, has_packet: np.ndarray,
         x_heard: np.ndarray, task_heard: np.ndarray, demand: np.ndarray, u_move: np.ndarray, levels: int,
         x_min: float, x_max: float, delta: float, phi: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One PSI round of the batch: hear (tighten the bounds), move, forget."""
    width = (x_max - x_min) / N_TASKS
    x, x_low, x_high = x.copy(), x_low.copy(), x_high.copy()
    weights = np.empty(N_TASKS)
    packet = -1
    for b in range(x.shape[0]):
        if has_packet[b]:
            packet += 1
        if not (has_packet[b] and free[b]):
            continue
        # psi_demand of this robot's believed demand.
        top = demand[b, 0]
        for t in range(1, N_TASKS):
            top = max(top, demand[b, t])
        for t in range(N_TASKS):
            scaled = math.ceil((demand[b, t] / top if top > 0 else 0.0) * levels)
            weights[t] = 1.0 if demand[b, t] <= 1 else min(max(scaled, 1.0), float(levels))
        # map_neighbour: where the neighbour's age lands in this robot's frame.
        own = _task_at(x[b], x_min, width)
        x_other = x_heard[packet]
        other = task_heard[packet] if task_heard[packet] >= 0 else _task_at(x_other, x_min, width)
        w_own = weights[own]
        mapped = x_other
        if other != own:
            lo_own = x_min + own * width
            lo_other = x_min + other * width
            ratio = weights[other] / w_own
            between = 0.0
            if other > own:
                for t in range(own + 1, other):
                    between += width * weights[t] / w_own
                mapped = lo_own + width + between + (x_other - lo_other) * ratio
            else:
                for t in range(other + 1, own):
                    between += width * weights[t] / w_own
                mapped = lo_own - between - (lo_other + width - x_other) * ratio
        mine = x[b]
        if mapped <= mine and mapped > x_low[b]:
            x_low[b] = mapped
        if mapped > mine and mapped < x_high[b]:
            x_high[b] = mapped
    for b in range(x.shape[0]):
        if not free[b]:
            continue
        gap_low = (x[b] - x_low[b]) * (2.0 if x_low[b] <= x_min else 1.0)
        gap_high = (x_high[b] - x[b]) * (2.0 if x_high[b] >= x_max else 1.0)
        if gap_low < gap_high:
            move = delta
        elif gap_high < gap_low:
            move = -delta
        else:
            move = (2.0 * u_move[b] - 1.0) * delta
        x[b] = min(max(x[b] + move, x_min), x_max)
        x_low[b] = max(x_low[b] - phi, x_min)
        x_high[b] = min(x_high[b] + phi, x_max)
    return x, x_low, x_high


_STREAM_MOVE = int(Stream.PSI_MOVE)


@nb.njit(cache=True)
def _drawn_act(seed_key: np.uint64, robots: np.ndarray, step: int, x: np.ndarray, x_low: np.ndarray,
               x_high: np.ndarray, free: np.ndarray, has_packet: np.ndarray, x_heard: np.ndarray,
               task_heard: np.ndarray, demand: np.ndarray, levels: int, x_min: float, x_max: float, delta: float,
               phi: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_act` with its move coins drawn here (``CounterRandom.uniform``'s)."""
    u_move = uniform_block(seed_key, _STREAM_MOVE, robots, step, 1, 0)[:, 0]
    return _act(x, x_low, x_high, free, has_packet, x_heard, task_heard, demand, u_move, levels, x_min, x_max, delta,
                phi)


@nb.njit(cache=True)
def _whole_table_step(packet: np.ndarray, p_task: np.ndarray, p_state: np.ndarray, p_work: np.ndarray,
                      p_heard: np.ndarray, table_ids: np.ndarray, step: int, work: np.ndarray, t_task: np.ndarray,
                      t_state: np.ndarray, t_work: np.ndarray, t_heard: np.ndarray, initial_0: float,
                      initial_1: float, initial_2: float, grown: float, p_data: np.ndarray, p_sender: np.ndarray,
                      free: np.ndarray, x: np.ndarray, x_low: np.ndarray, x_high: np.ndarray, robots: np.ndarray,
                      seed_key: np.uint64, levels: int, x_min: float, x_max: float, delta: float, phi: float
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:meth:`GossipAllocator.step` of PSI with whole tables, as one call: hear the neighbours'
    ages and tasks (before the merge: the packets may be views of the table), merge, note
    oneself with the age's task, believe the demand, :func:`_drawn_act`, note oneself with the
    new age's task. Returns the ages, bounds, tasks, their AITA labels and the believed demand;
    the template's kernels in its order."""
    heard = 0
    for b in range(packet.shape[0]):
        if packet[b] >= 0:
            heard += 1
    x_heard = np.empty(heard)
    task_heard = np.empty(heard, np.int64)
    k = 0
    for b in range(packet.shape[0]):
        src = packet[b]
        if src >= 0:
            x_heard[k] = p_data[src, 0]
            task_heard[k] = p_task[src, p_sender[src]]
            k += 1
    task = _tasks_of(x, x_min, x_max)
    demand = _refresh(packet, p_task, p_state, p_work, p_heard, table_ids, step, task, compiled_state_of(task), work,
                      t_task, t_state, t_work, t_heard, initial_0, initial_1, initial_2, grown)
    x, x_low, x_high = _drawn_act(seed_key, robots, step, x, x_low, x_high, free, packet >= 0, x_heard, task_heard,
                                  demand, levels, x_min, x_max, delta, phi)
    new_task = _tasks_of(x, x_min, x_max)
    labelled = compiled_state_of(new_task)
    _note_self(table_ids, step, new_task, labelled, work, t_task, t_state, t_work, t_heard)
    return x, x_low, x_high, new_task, labelled, demand
