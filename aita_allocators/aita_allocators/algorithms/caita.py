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
        """Apply the nest's reply, then decide whether to report now or walk home."""
        params = self.params
        aita = state.aita.copy()
        last_contact, last_report = state.last_contact.copy(), state.last_report.copy()
        applied = obs.reply.delivered & ~obs.carrying
        aita.task[applied] = obs.reply.task[applied]
        aita.state[applied] = obs.reply.state[applied]
        aita.potential[applied] = obs.reply.potential[applied]
        last_contact[obs.reply.delivered] = obs.step
        home_free = obs.in_dump & ~obs.carrying & obs.active
        report = home_free & (obs.step - last_report >= params.report_interval)
        last_report[report] = obs.step
        since = last_contact if params.timer_from == "contact" else np.maximum(last_report, 0)
        go_home = (obs.step - since >= params.report_period) & ~obs.carrying
        batch = obs.robot_ids.shape[0]
        decision = Decision(task=aita.task, state=aita.state, potential=aita.potential, go_home=go_home,
                            report=report, demand_belief=np.full((batch, N_TASKS), np.nan))
        return CaitaState(aita, last_contact, last_report), decision

    def packets(self, state: CaitaState) -> Packets:
        """CAITA robots do not gossip."""
        return Packets.empty(self.context.roster)
