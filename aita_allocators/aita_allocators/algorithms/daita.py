"""DAITA: distributed AITA. Each robot runs AITA on its own belief of demand and supply,
built from what it hears: its memory of every robot's task, state and cumulative work,
refreshed by gossip (every packet carries the sender's whole memory).

``gossip: own_status`` is the thesis program's messaging instead: a packet carries only its
sender's own task, state and cumulative work (:class:`OwnStatus`; the table then keeps its
sums as it goes, so a step costs the same at any swarm size), and a receiver takes a given
sender at most once per window of ``accept_window`` .. ``accept_window`` + N steps (drawn
anew at each accepted packet); with ``gone_after: 150``, ``round_period: 1`` and
``rounds_while_carrying: true`` it is the thesis' DAITA.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Literal

import numba as nb
import numpy as np

from aita_allocators.core.aita import AitaParams, AitaState, aita_step, compiled_step_args, fuses_feedback, keyed_step
from aita_allocators.core.gossip import Belief, GossipAllocator
from aita_allocators.core.gossip_table import GossipTable, _note_self, _refresh, _supply
from aita_allocators.core.interface import Context, Decision, Inbox, Observation
from aita_allocators.core.random import Stream, uniform_at
from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import FIRST_WORKING_STATE, N_TASKS


@dataclass(frozen=True)
class DaitaParams:
    """AITA's knobs, and how often a robot runs its round."""

    aita: AitaParams
    # Steps between two AITA rounds. Gossip needs a few steps to spread a change through the
    # swarm (one packet per robot per step); rounds faster than that act on stale supply and
    # the swarm overshoots back and forth.
    round_period: int
    # What a packet carries: the sender's whole table (table) or only its own status.
    gossip: Literal["table", "own_status"]
    # own_status: a receiver takes a sender at most once per window of accept_window ..
    # accept_window + N steps.
    accept_window: int
    # Carriers run their rounds too (the thesis' program); else they keep their state.
    rounds_while_carrying: bool

    def validate(self, prefix: str) -> None:
        require(self.round_period >= 1, sub(prefix, "round_period"), "must be >= 1 step")
        require(self.accept_window >= 0, sub(prefix, "accept_window"), "must be >= 0 steps")


@dataclass
class DaitaState:
    """AITA state plus memory, per hosted robot."""

    aita: AitaState
    memory: GossipTable
    # own_status: [B, N] the first step at which each sender is taken again.
    accept_from: np.ndarray


class Daita(GossipAllocator[DaitaState, DaitaParams]):
    """Distributed ant-inspired task allocation."""

    name = "daita"
    # ClassVar[type[Any]]: variants (daita_plus) bring a subclass of DaitaParams.
    Params: ClassVar[type[Any]] = DaitaParams

    def __init__(self, params: DaitaParams, context: Context) -> None:
        super().__init__(params, context)
        # The whole step in one compiled call (:func:`_whole_table_step`) where none of it is a
        # variant's: whole-table gossip, AITA's own round, a feedback the round computes. A
        # robot node's step of a dozen compiled and array calls cost ~15 us; one costs ~7.
        self._fused = (type(self)._round is Daita._round and params.gossip == "table"
                       and fuses_feedback(params.aita))
        self._round_args = compiled_step_args(params.aita) if self._fused else None

    def step(self, state: DaitaState, obs: Observation) -> tuple[DaitaState, Decision]:
        """The template's step (:class:`GossipAllocator`), in one compiled call where it can be."""
        if not self._fused or type(state.memory) is not GossipTable:
            return super().step(state, obs)
        assert self._round_args is not None
        table, aita = state.memory, state.aita
        new_state, new_task, new_rho, believed = _whole_table_step(
            *table.kernel_inputs(obs.inbox, obs.step, obs.work_done, self.context.demand),
            self.context.gone_after, obs.step % self.params.round_period == 0,
            np.asarray(self.free(obs), np.bool_), aita.state, aita.task, aita.potential,
            np.asarray(obs.robot_ids, np.int64),
            self.rng.seed_key, *self._round_args)
        if new_state is not aita.state:
            state.aita = AitaState(new_state, new_task, new_rho)
        batch = new_state.shape[0]
        return state, Decision(task=new_task, state=new_state, potential=new_rho, go_home=np.zeros(batch, bool),
                               report=np.zeros(batch, bool), demand_belief=believed)

    def initial_state(self, robot_ids: np.ndarray) -> DaitaState:
        """Resting, knowing nobody."""
        ids = np.asarray(robot_ids, np.int64)
        # The windows only under own_status (an [B, N] array is what a 10,000-robot batch can spare least).
        windows = self.context.roster if self.params.gossip == "own_status" else 0
        return DaitaState(AitaState.initial(ids.shape[0], N_TASKS), self.new_table(ids),
                          np.zeros((ids.shape[0], windows), np.int64))

    def accept(self, state: DaitaState, obs: Observation) -> Inbox:
        """own_status: the packets whose sender is not inside its window of this receiver."""
        if self.params.gossip == "table":
            return obs.inbox
        kept = _accept(self.rng.seed_key, int(Stream.GOSSIP_WINDOW), np.asarray(obs.inbox.packet, np.int64),
                       np.asarray(obs.inbox.packets.sender, np.int64), np.asarray(obs.robot_ids, np.int64),
                       obs.step, state.accept_from, self.params.accept_window, self.context.roster)
        return Inbox(packet=kept, packets=obs.inbox.packets)

    def free(self, obs: Observation) -> np.ndarray:
        """Carriers take part in rounds only with ``rounds_while_carrying``."""
        return obs.active if self.params.rounds_while_carrying else ~obs.carrying & obs.active

    def round_period(self) -> int:
        """Rounds wait for gossip to spread (see :class:`DaitaParams`)."""
        return self.params.round_period

    def labels(self, state: DaitaState) -> tuple[np.ndarray, np.ndarray]:
        """The AITA task and state."""
        return state.aita.task, state.aita.state

    def act(self, state: DaitaState, obs: Observation, belief: Belief, free: np.ndarray) -> DaitaState:
        """One AITA round of the free robots on their believed deficits (the state in place)."""
        if free.any():
            state.aita = self._round(state, belief.deficit(), obs, free)
        return state

    def decide(self, state: DaitaState, belief: Belief, task: np.ndarray, aita_state: np.ndarray) -> Decision:
        """The AITA task, state and potentials; the believed demand."""
        batch = task.shape[0]
        return Decision(task=task, state=aita_state, potential=state.aita.potential,
                        go_home=np.zeros(batch, bool), report=np.zeros(batch, bool), demand_belief=belief.demand)

    def _round(self, state: DaitaState, deficit: np.ndarray, obs: Observation, free: np.ndarray) -> AitaState:
        """One AITA round of the free robots on their believed deficits (variants override)."""
        return aita_step(state.aita, deficit, obs.robot_ids, obs.step, self.rng, self.params.aita, free)


@nb.njit(cache=True)
def _accept(seed_key: np.uint64, stream: int, packet: np.ndarray, sender: np.ndarray, robot_ids: np.ndarray,
            step: int, accept_from: np.ndarray, accept_window: int, roster: int) -> np.ndarray:
    """The delivered packets a receiver takes: each sender at most once per window; a taken
    packet opens the next window of ``accept_window`` + a uniform draw in 0 .. roster steps
    (:meth:`CounterRandom.integers` keyed by receiver and step)."""
    kept = packet.copy()
    for b in range(packet.shape[0]):
        src = packet[b]
        if src < 0:
            continue
        s = sender[src]
        if step >= accept_from[b, s]:
            drawn = np.int64(uniform_at(seed_key, stream, robot_ids[b], step, 0, 0) * (roster + 1))
            accept_from[b, s] = step + accept_window + (drawn if drawn < roster else roster)
        else:
            kept[b] = -1
    return kept


@nb.njit(cache=True)
def _whole_table_step(packet: np.ndarray, p_task: np.ndarray, p_state: np.ndarray, p_work: np.ndarray,
                      p_heard: np.ndarray, robot_ids: np.ndarray, step: int, work: np.ndarray, t_task: np.ndarray,
                      t_state: np.ndarray, t_work: np.ndarray, t_heard: np.ndarray, initial_0: float,
                      initial_1: float, initial_2: float, grown: float, gone_after: int, round_step: bool,
                      free: np.ndarray, state: np.ndarray, task: np.ndarray, rho: np.ndarray, robots: np.ndarray,
                      seed_key: np.uint64,
                      feedback: int, lack_at_zero: bool, gamma: float, top: int, rule: int, ceiling: int,
                      p_join: float, p_reserve: float
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:meth:`GossipAllocator.step` of DAITA with whole tables, as one call: merge the packets,
    note oneself, believe the demand; on a round step with a free robot, the believed deficits
    (demand minus supply) and :func:`keyed_step`; note oneself again. Returns the AITA arrays
    (the same objects when no round ran) and the believed demand. The same kernels in the same
    order as the template, so the results are the template's to the bit."""
    demand = _refresh(packet, p_task, p_state, p_work, p_heard, robot_ids, step, task, state, work, t_task, t_state,
                      t_work, t_heard, initial_0, initial_1, initial_2, grown)
    if round_step and free.any():
        supply = _supply(t_task, t_state, t_heard, step, gone_after, N_TASKS, FIRST_WORKING_STATE)
        state, task, rho = keyed_step(state, task, rho, demand - supply, robots, step, seed_key, feedback,
                                      lack_at_zero, gamma, top, rule, ceiling, p_join, p_reserve, free)
    _note_self(robot_ids, step, task, state, work, t_task, t_state, t_work, t_heard)
    return state, task, rho, demand
