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
from typing import Any

import numba as nb
import numpy as np

from aita_allocators.algorithms.caita import CaitaParams
from aita_allocators.core.aita import AitaState, aita_step, compiled_step_args, fuses_feedback, keyed_step
from aita_allocators.core.demand import demand_from_work, demand_of_totals, growth
from aita_allocators.core.interface import Context
from aita_allocators.core.vocabulary import FIRST_WORKING_STATE, N_TASKS, NO_TASK, State, is_working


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
        # This step's changes, per robot, until a later step's first report commits them.
        self._staged = np.zeros(n, np.bool_)
        self._staged_task = np.full(n, NO_TASK, np.int8)
        self._staged_state = np.full(n, State.RESTING, np.int8)
        self._staged_work = np.zeros((n, N_TASKS), np.uint32)
        self._staged_step = -1
        # The whole answer is one compiled call when AITA's step is (its feedback fused): as
        # views, round and staging from Python it cost about as much as the rest of a step.
        self._compiled = compiled_step_args(params.aita) if fuses_feedback(params.aita) else None

    def _commit(self) -> None:
        _commit(self._staged, self._staged_task, self._staged_state, self._staged_work, self._staged_step, self.task,
                self.state, self.work, self.last_report)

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
        initial = self.context.demand.initial
        r_task, r_state = np.asarray(reports.task, np.int8), np.asarray(reports.state, np.int8)
        r_potential, r_work = np.asarray(reports.potential, np.int16), np.asarray(reports.work, np.uint32)
        active = ~np.asarray(reports.carrying, np.bool_)
        views = (ids, r_task, r_state, r_work, self.task, self.state, self.work, self.last_report, step,
                 self.context.gone_after, float(initial[0]), float(initial[1]), float(initial[2]),
                 growth(self.context.demand, step))
        staging = (self._staged, self._staged_task, self._staged_state, self._staged_work)
        if self._compiled is not None:
            state, task, potential, demand = _answer(views, r_potential, active, self.context.rng.seed_key,
                                                     self._compiled, staging)
            return Replies(robot_ids=ids, task=task, state=state, potential=potential, demand=demand)
        demand, supply = _judged_views(*views)
        # aita_step returns new arrays and leaves these as they are.
        new = aita_step(AitaState(r_state, r_task, r_potential), demand - supply, ids, step, self.context.rng,
                        self.params.aita, active=active)
        _stage(ids, new.task, new.state, r_work, *staging)
        return Replies(robot_ids=ids, task=new.task, state=new.state, potential=new.potential, demand=demand)


@nb.njit(cache=True)
def _answer(views: tuple[Any, ...], potential: np.ndarray, active: np.ndarray, seed_key: np.uint64,
            compiled: tuple[Any, ...], staging: tuple[np.ndarray, ...]
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:meth:`InformationCentre.handle` in one call: the judged views, AITA's keyed step on
    their deficit (:func:`keyed_step` with ``compiled``, its parameters), the answers staged.
    Returns the new states, tasks, potentials and the demand per reporter."""
    ids, r_task, r_state, r_work, step = views[0], views[1], views[2], views[3], views[8]
    demand, supply = _judged_views(*views)
    feedback, lack_at_zero, gamma, top, rule, ceiling, p_join, p_reserve = compiled
    state, task, rho = keyed_step(r_state, r_task, potential, demand - supply, ids, step, seed_key, feedback,
                                  lack_at_zero, gamma, top, rule, ceiling, p_join, p_reserve, active)
    _stage(ids, task, state, r_work, *staging)
    return state, task, rho, demand


@nb.njit(cache=True)
def _stage(ids: np.ndarray, task: np.ndarray, state: np.ndarray, work: np.ndarray, staged: np.ndarray,
           staged_task: np.ndarray, staged_state: np.ndarray, staged_work: np.ndarray) -> None:
    """Keep this step's answers until the step is over: the last answer's task and state per
    robot, and the largest work counters reported (they only grow)."""
    for r in range(ids.shape[0]):
        j = ids[r]
        if not staged[j]:
            staged[j] = True
            staged_work[j] = 0
        staged_task[j], staged_state[j] = task[r], state[r]
        for t in range(N_TASKS):
            staged_work[j, t] = max(staged_work[j, t], work[r, t])


@nb.njit(cache=True)
def _commit(staged: np.ndarray, staged_task: np.ndarray, staged_state: np.ndarray, staged_work: np.ndarray,
            step: int, task: np.ndarray, state: np.ndarray, work: np.ndarray, last_report: np.ndarray) -> None:
    """The staged step's answers into the table, in place; nothing stays staged."""
    for j in range(staged.shape[0]):
        if staged[j]:
            task[j], state[j], last_report[j] = staged_task[j], staged_state[j], step
            for t in range(N_TASKS):
                work[j, t] = max(work[j, t], staged_work[j, t])
            staged[j] = False


@nb.njit(cache=True, inline="always")
def _supplies(task: int, state: int) -> bool:
    return state >= FIRST_WORKING_STATE and task >= 0


@nb.njit(cache=True)
def _judged_views(ids: np.ndarray, r_task: np.ndarray, r_state: np.ndarray, r_work: np.ndarray, task: np.ndarray,
                  state: np.ndarray, work: np.ndarray, last_report: np.ndarray, step: int, gone_after: int,
                  initial_0: float, initial_1: float, initial_2: float, grown: float
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Per reporter, the demand [R, 3] and supply [R, 3] of the committed table with the
    reporter's own row replaced by its report: supply counts the rows still counted and
    working, the reporter's old row out and its new one in; demand follows the table's total
    work plus whatever the report adds (work only grows), in :func:`demand_from_work`'s float
    operations and order."""
    n = task.shape[0]
    counted = np.empty(n, np.bool_)
    supply_base = np.zeros(N_TASKS, np.int64)
    total = np.zeros(N_TASKS, np.int64)
    for j in range(n):
        counted[j] = last_report[j] >= 0 and step - last_report[j] <= gone_after and _supplies(task[j], state[j])
        if counted[j]:
            supply_base[task[j]] += 1
        for t in range(N_TASKS):
            total[t] += work[j, t]
    rows = ids.shape[0]
    demand = np.empty((rows, N_TASKS))
    supply = np.empty((rows, N_TASKS), np.int64)
    w = np.empty(N_TASKS)
    for r in range(rows):
        j = ids[r]
        supply[r] = supply_base
        if counted[j]:
            supply[r, task[j]] -= 1
        if _supplies(r_task[r], r_state[r]):
            supply[r, r_task[r]] += 1
        for t in range(N_TASKS):
            w[t] = float(total[t] + max(np.int64(r_work[r, t]) - np.int64(work[j, t]), 0))
        demand[r, 0], demand[r, 1], demand[r, 2] = demand_of_totals(initial_0, initial_1, initial_2, grown, w[0],
                                                                    w[1], w[2])
    return demand, supply
