"""The nest as the radio sees it: CAITA's two legs, one implementation for both engines.

A report travels to the nest (lost with the radio's noise, keyed by robot and step); the
information centre answers every report that arrived; the reply travels back (lost the same
way). The in-process engine passes a step's reports as one batch, the ROS nest node one
report per service call: the centre judges every report of a step against the table of the
step before, and the draws are keyed by robot, so both give the same answers and counts.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numba as nb
import numpy as np

from aita_allocators.algorithms.information_centre import Replies, Reports
from aita_allocators.core.interface import NestReply
from aita_allocators.core.vocabulary import N_TASKS
from aita_sim.radio import Medium, RadioCounts


@dataclass
class Exchange:
    """The outcome of one step's reports, row for row with the reports."""

    reached: np.ndarray  # bool [R]: the report reached the nest
    answered: np.ndarray  # bool [R]: the reply reached the robot
    task: np.ndarray  # int8 [R], the reply (meaningful where answered)
    state: np.ndarray  # int8 [R]
    potential: np.ndarray  # int16 [R, 3]
    demand: np.ndarray  # float64 [R, 3], the nest's view of the demand
    counts: RadioCounts


class ReportHandler(Protocol):
    """The information centre of an allocator with a nest side (``Allocator.information_centre``)."""

    def handle(self, reports: Reports) -> Replies:
        """Answer a batch of reports of one step."""


def exchange(information_centre: ReportHandler, medium: Medium, reports: Reports) -> Exchange:
    """Carry ``reports`` (one step's) to the nest's information centre and its replies back."""
    ids = np.asarray(reports.robot_ids, np.int64)
    rows = ids.shape[0]
    reached, answered = medium.round_trip(reports.step, ids)
    hits = int(np.count_nonzero(reached))
    if hits == rows and rows:  # the common case: the batch and the replies pass as they are
        replies = information_centre.handle(reports)
        task, state, potential, demand = replies.task, replies.state, replies.potential, replies.demand
    else:  # only the reports that reached the nest; their replies spread back to their rows
        answers = _NO_REPLIES
        if hits:
            replies = information_centre.handle(reports_where(
                reports.step, reached, ids, reports.task, reports.state, reports.potential, reports.work,
                reports.carrying))
            answers = (replies.task, replies.state, replies.potential, replies.demand)
        task, state, potential, demand = _spread(reached, *answers)
    sent = rows + hits
    delivered = hits + int(np.count_nonzero(answered))
    return Exchange(reached=reached, answered=answered, task=task, state=state, potential=potential, demand=demand,
                    counts=RadioCounts(sent=sent, lost=sent - delivered, delivered=delivered))


def reports_where(step: int, keep: np.ndarray, robot_ids: np.ndarray, task: np.ndarray, state: np.ndarray,
                  potential: np.ndarray, work: np.ndarray, carrying: np.ndarray) -> Reports:
    """The reports of step ``step`` of the rows ``keep`` marks, from columns row for row with
    it (one compiled call: seven numpy takes cost a step's exchange more than the centre's answer)."""
    return Reports(step, *_rows_where(keep, robot_ids, task, state, potential, work, carrying))


# What _spread takes when no report reached the nest.
_NO_REPLIES = (np.zeros(0, np.int8), np.zeros(0, np.int8), np.zeros((0, N_TASKS), np.int16), np.zeros((0, N_TASKS)))


@nb.njit(cache=True)
def _rows_where(keep: np.ndarray, ids: np.ndarray, task: np.ndarray, state: np.ndarray, potential: np.ndarray,
                work: np.ndarray, carrying: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`reports_where`'s columns."""
    at = np.flatnonzero(keep)
    return ids[at], task[at], state[at], potential[at], work[at], carrying[at]


@nb.njit(cache=True)
def _spread(keep: np.ndarray, task: np.ndarray, state: np.ndarray, potential: np.ndarray, demand: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Replies to the rows ``keep`` marks, in order, spread back to every row (zeros elsewhere)."""
    rows = keep.shape[0]
    out_task, out_state = np.zeros(rows, np.int8), np.zeros(rows, np.int8)
    out_potential, out_demand = np.zeros((rows, N_TASKS), np.int16), np.zeros((rows, N_TASKS))
    h = 0
    for r in range(rows):
        if keep[r]:
            out_task[r], out_state[r] = task[h], state[h]
            out_potential[r], out_demand[r] = potential[h], demand[h]
            h += 1
    return out_task, out_state, out_potential, out_demand


def replies_by_robot(robots: int, reporters: np.ndarray, legs: Exchange) -> NestReply:
    """Each of ``robots`` robots' reply from an exchange of the reports of ``reporters`` (robot
    ids, row for row with the exchange): the answers that got back, nothing for the rest."""
    return NestReply(*_replies_by_robot(robots, np.asarray(reporters, np.int64), legs.answered, legs.task,
                                        legs.state, legs.potential))


@nb.njit(cache=True)
def _replies_by_robot(robots: int, reporters: np.ndarray, answered: np.ndarray, task: np.ndarray, state: np.ndarray,
                      potential: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    delivered = np.zeros(robots, np.bool_)
    out_task, out_state = np.zeros(robots, np.int8), np.zeros(robots, np.int8)
    out_potential = np.zeros((robots, N_TASKS), np.int16)
    for r in range(reporters.shape[0]):
        if answered[r]:
            j = reporters[r]
            delivered[j], out_task[j], out_state[j] = True, task[r], state[r]
            out_potential[j] = potential[r]
    return delivered, out_task, out_state, out_potential
