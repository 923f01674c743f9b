"""CAITA, the nest side: the information centre and its table of global knowledge.

For every robot the table holds its task, state, cumulative work and when it last
reported. Each report updates the robot's row, and the centre runs one AITA round for that
robot on the centre's view (demand from the reported work, supply from the rows of robots
not gone) and replies with the new task, state and potentials.

Determinism: every report of step k is judged against the table as it stood at the end of
step k-1 (plus the reporter's own news), and the changes of step k are committed when the
first report of a later step arrives. So the order in which a step's reports reach the
nest, over DDS or in a loop, never changes an answer.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aita_allocators.algorithms.caita import CaitaParams
from aita_allocators.core.aita import AitaState, aita_step
from aita_allocators.core.demand import demand_from_work
from aita_allocators.core.interface import Context
from aita_allocators.core.vocabulary import N_TASKS, NO_TASK, State, is_working


@dataclass
class Reports:
    """A batch of reports that reached the nest at one step."""

    step: int
    robot_ids: np.ndarray  # int [R]
    task: np.ndarray  # int8 [R]
    state: np.ndarray  # int8 [R]
    potential: np.ndarray  # int16 [R, 3]
    work: np.ndarray  # uint32 [R, 3], cumulative
    carrying: np.ndarray  # bool [R]


@dataclass
class Replies:
    """The nest's answers, row for row with the :class:`Reports` they answer."""

    robot_ids: np.ndarray
    task: np.ndarray
    state: np.ndarray
    potential: np.ndarray
    demand: np.ndarray  # float64 [R, 3], the nest's view of the demand


@dataclass
class CentreView:
    """What the nest believes at a step: demand and supply per task, who is gone."""

    demand: np.ndarray  # [3]
    supply: np.ndarray  # [3]
    gone: np.ndarray  # bool [N]


class InformationCentre:
    """The nest's logic, a plain object: the ROS nest node and the in-process engine wrap it."""

    def __init__(self, params: CaitaParams, context: Context) -> None:
        self.params = params
        self.context = context
        n = context.roster
        self.task = np.full(n, NO_TASK, np.int8)
        self.state = np.full(n, State.RESTING, np.int8)
        self.work = np.zeros((n, N_TASKS), np.uint32)
        self.last_report = np.full(n, -1, np.int64)
        self._staged: list[tuple[Reports, AitaState]] = []
        self._staged_step = -1

    def _commit(self) -> None:
        for reports, new in self._staged:
            ids = reports.robot_ids
            self.task[ids], self.state[ids] = new.task, new.state
            self.work[ids] = np.maximum(self.work[ids], reports.work)
            self.last_report[ids] = reports.step
        self._staged.clear()

    def _counted(self, step: int) -> np.ndarray:
        return (self.last_report >= 0) & (step - self.last_report <= self.context.gone_after)

    def view(self, step: int) -> CentreView:
        """The committed view (every step before ``step``), for analysis and perception error."""
        if step > self._staged_step:
            self._commit()
        counted = self._counted(step)
        working = counted & is_working(self.state) & (self.task >= 0)
        supply = np.bincount(self.task[working], minlength=N_TASKS)[:N_TASKS]
        demand = demand_from_work(self.context.demand, step, self.work.sum(axis=0, dtype=np.int64))
        return CentreView(demand=demand, supply=supply, gone=~counted & (self.last_report >= 0))

    def handle(self, reports: Reports) -> Replies:
        """Answer a batch of reports of one step (call as often as reports arrive)."""
        if reports.step < self._staged_step:
            raise ValueError(f"report of step {reports.step} after step {self._staged_step}")
        if reports.step > self._staged_step:
            self._commit()
            self._staged_step = reports.step
        ids = np.asarray(reports.robot_ids, np.int64)
        step = reports.step
        base = self.view(step)
        # Each reporter's own news replaces its row in the view it is judged on.
        old_row = np.zeros((ids.shape[0], N_TASKS), np.int64)
        was_counted = self._counted(step)[ids] & is_working(self.state[ids]) & (self.task[ids] >= 0)
        old_row[np.flatnonzero(was_counted), self.task[ids][was_counted]] = 1
        new_row = np.zeros_like(old_row)
        now_working = is_working(reports.state) & (reports.task >= 0)
        new_row[np.flatnonzero(now_working), reports.task[now_working]] = 1
        supply = base.supply[None, :] - old_row + new_row
        extra_work = np.maximum(reports.work.astype(np.int64) - self.work[ids].astype(np.int64), 0)
        total = self.work.sum(axis=0, dtype=np.int64)[None, :] + extra_work
        demand = demand_from_work(self.context.demand, step, total)
        current = AitaState(np.asarray(reports.state, np.int8).copy(), np.asarray(reports.task, np.int8).copy(),
                            np.asarray(reports.potential, np.int16).copy())
        new = aita_step(current, demand - supply, ids, step, self.context.rng, self.params.aita,
                        active=~np.asarray(reports.carrying, bool))
        self._staged.append((Reports(step, ids, reports.task, reports.state, reports.potential,
                                     np.asarray(reports.work, np.uint32), reports.carrying), new))
        return Replies(robot_ids=ids, task=new.task, state=new.state, potential=new.potential, demand=demand)
