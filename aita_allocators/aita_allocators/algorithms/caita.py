"""CAITA, the robot side: report to the nest when home, obey its replies.

A robot in the dump area, not carrying, reports at most every ``report_interval`` steps;
one that has not heard from the nest (or, ``timer_from: attempt``, not reported) for
``report_period`` steps walks home to report. A
reply (to last step's report) replaces the robot's task, state and potentials, unless the
robot picked up a resource in between (then it keeps its task and reports again later). A
lost report or reply leaves the robot on its last assignment: the nest is a single point
of failure. The nest's logic is :class:`~aita_allocators.algorithms.information_centre.InformationCentre`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Literal

import numba as nb
import numpy as np

from aita_allocators.core.aita import AitaParams, AitaState
from aita_allocators.core.interface import Allocator, Decision, Observation, Packets
from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import N_TASKS

_NEVER = -(2**62)


@dataclass(frozen=True)
class CaitaParams:
    """When robots report; ``aita`` is what the nest runs for them."""

    aita: AitaParams
    # A robot that has not heard from the nest for this many steps walks home (thesis: 600).
    report_period: int
    # Minimum steps between two reports of a robot that stays home.
    report_interval: int
    # What the walk-home timer counts from: the last reply (contact) or the last report sent,
    # answered or not (attempt: the thesis' program).
    timer_from: Literal["contact", "attempt"]

    def validate(self, prefix: str) -> None:
        require(self.report_period >= 1, sub(prefix, "report_period"), "must be >= 1 step")
        require(self.report_interval >= 1, sub(prefix, "report_interval"), "must be >= 1 step")


@dataclass
class CaitaState:
    """The last assignment and when the nest was last heard from / reported to."""

    aita: AitaState
    last_contact: np.ndarray  # int64 [B], step of the last reply received
    last_report: np.ndarray  # int64 [B], step of the last report sent


class Caita(Allocator[CaitaState, CaitaParams]):
    """Centralised ant-inspired task allocation, robot side."""

    name = "caita"
    # ClassVar[type[Any]]: variants (the nest auction) bring a subclass of CaitaParams.
    Params: ClassVar[type[Any]] = CaitaParams
    broadcasts = False
    information_centre = "aita_allocators.algorithms.information_centre:InformationCentre"

    def initial_state(self, robot_ids: np.ndarray) -> CaitaState:
        """Resting, never reported."""
        batch = np.asarray(robot_ids).shape[0]
        return CaitaState(AitaState.initial(batch, N_TASKS), np.zeros(batch, np.int64),
                          np.full(batch, _NEVER, np.int64))

    def step(self, state: CaitaState, obs: Observation) -> tuple[CaitaState, Decision]:
        """Apply the nest's reply, then decide whether to report now or walk home (one
        compiled call: as a dozen array operations it cost more than the nest's answer)."""
        params, reply = self.params, obs.reply
        task, aita_state, potential, last_contact, last_report, go_home, report = _step(
            obs.step, state.aita.task, state.aita.state, state.aita.potential, state.last_contact, state.last_report,
            reply.delivered, reply.task, reply.state, reply.potential, obs.carrying, obs.in_dump, obs.active,
            params.report_interval, params.report_period, params.timer_from == "contact")
        batch = obs.robot_ids.shape[0]
        decision = Decision(task=task, state=aita_state, potential=potential, go_home=go_home, report=report,
                            demand_belief=np.full((batch, N_TASKS), np.nan))
        return CaitaState(AitaState(aita_state, task, potential), last_contact, last_report), decision

    def packets(self, state: CaitaState) -> Packets:
        """CAITA robots do not gossip."""
        return self.no_packets()


@nb.njit(cache=True)
def _step(step: int, task: np.ndarray, state: np.ndarray, potential: np.ndarray, last_contact: np.ndarray,
          last_report: np.ndarray, delivered: np.ndarray, reply_task: np.ndarray, reply_state: np.ndarray,
          reply_potential: np.ndarray, carrying: np.ndarray, in_dump: np.ndarray, active: np.ndarray,
          report_interval: int, report_period: int, from_contact: bool
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:meth:`Caita.step` on new arrays: a delivered reply replaces the assignment of a robot
    not carrying and counts as contact; a robot home, free and in the arena reports once
    ``report_interval`` steps passed since its last report; one that has not had contact (or
    not reported) for ``report_period`` steps walks home unless it carries."""
    task, state, potential = task.copy(), state.copy(), potential.copy()
    last_contact, last_report = last_contact.copy(), last_report.copy()
    batch = task.shape[0]
    go_home, report = np.empty(batch, np.bool_), np.empty(batch, np.bool_)
    for b in range(batch):
        if delivered[b]:
            if not carrying[b]:
                task[b], state[b] = reply_task[b], reply_state[b]
                potential[b] = reply_potential[b]
            last_contact[b] = step
        report[b] = in_dump[b] and not carrying[b] and active[b] and step - last_report[b] >= report_interval
        if report[b]:
            last_report[b] = step
        since = last_contact[b] if from_contact else max(last_report[b], 0)
        go_home[b] = step - since >= report_period and not carrying[b]
    return task, state, potential, last_contact, last_report, go_home, report
