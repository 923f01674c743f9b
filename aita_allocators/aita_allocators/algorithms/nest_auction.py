"""Nest auction: MURDOCH-style contracts (Gerkey and Mataric, 2002) for the centralised
setting. The robot side is CAITA's (report when home, walk home when the nest has not been
heard for a while, obey the reply); the nest side is :class:`AuctionCentre`.

The nest auctions units of demand: a reporting robot is a bidder for the tasks with unfilled
units (demand minus live contracts), bidding its experience there (units it delivered). It
wins the open task where its bid is highest among this step's bidders for it. A winner holds
a contract that it renews by reporting again; a contract not renewed within
``contract_steps`` lapses and its unit goes back on offer. When demand falls below the
contracts of a task, the renewing holders with the least experience are released first.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from aita_allocators.algorithms.caita import Caita, CaitaParams
from aita_allocators.algorithms.information_centre import CentreView, Replies, Reports
from aita_allocators.core.demand import demand_from_work, demand_of_totals, growth
from aita_allocators.core.interface import Context
from aita_allocators.core.simple_states import state_of
from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import N_TASKS, NO_TASK


@dataclass(frozen=True)
class NestAuctionParams(CaitaParams):
    """CAITA's reporting rules plus the contract length."""

    # Steps a contract lasts unless renewed by a report (longer than report_period, so a
    # robot that walks home on time keeps it).
    contract_steps: int

    def validate(self, prefix: str) -> None:
        super().validate(prefix)
        require(self.contract_steps > self.report_period, sub(prefix, "contract_steps"),
                "must be longer than report_period (or every contract lapses before renewal)")


class NestAuction(Caita):
    """MURDOCH-style nest auction, robot side (CAITA's)."""

    name = "nest_auction"
    Params = NestAuctionParams
    information_centre = "aita_allocators.algorithms.nest_auction:AuctionCentre"


class AuctionCentre:
    """The auctioneer: contracts per robot, awarded and renewed at reports."""

    def __init__(self, params: NestAuctionParams, context: Context) -> None:
        self.params = params
        self.context = context
        n = context.roster
        self.task = np.full(n, NO_TASK, np.int8)  # the contract's task, NO_TASK for none
        self.expires = np.full(n, -1, np.int64)
        self.work = np.zeros((n, N_TASKS), np.uint32)
        self.last_report = np.full(n, -1, np.int64)

    def _live(self, step: int) -> np.ndarray:
        return (self.task >= 0) & (self.expires >= step)

    def view(self, step: int) -> CentreView:
        """Demand from the reported work, supply = live contracts per task."""
        live = self._live(step)
        supply = np.bincount(self.task[live], minlength=N_TASKS)[:N_TASKS]
        demand = demand_from_work(self.context.demand, step, self.work.sum(axis=0, dtype=np.int64))
        gone = (self.last_report >= 0) & (step - self.last_report > self.context.gone_after)
        return CentreView(demand=demand, supply=supply, gone=gone)

    def handle(self, reports: Reports) -> Replies:
        """Renew, release or award contracts for this step's reporters (one compiled call)."""
        step, ids = reports.step, np.asarray(reports.robot_ids, np.int64)
        initial = self.context.demand.initial
        task, demand = _auction(ids, np.asarray(reports.work, np.uint32), np.asarray(reports.task, np.int8),
                                np.asarray(reports.carrying, np.bool_), step, self.params.contract_steps, self.task,
                                self.expires, self.work, self.last_report, float(initial[0]), float(initial[1]),
                                float(initial[2]), growth(self.context.demand, step))
        state = state_of(task)  # a contract's holder works, everyone else rests
        return Replies(robot_ids=ids, task=task, state=state, potential=np.zeros((ids.shape[0], N_TASKS), np.int16),
                       demand=np.repeat(demand[None, :], ids.shape[0], axis=0))


@nb.njit(cache=True)
def _auction(ids: np.ndarray, r_work: np.ndarray, r_task: np.ndarray, carrying: np.ndarray, step: int,
             contract_steps: int, task: np.ndarray, expires: np.ndarray, work: np.ndarray, last_report: np.ndarray,
             initial_0: float, initial_1: float, initial_2: float, grown: float) -> tuple[np.ndarray, np.ndarray]:
    """One step's reports through the auction, in place on the centre's arrays: their work and
    report step taken in, lapsed contracts cleared; holders of over-subscribed tasks released,
    least experienced first (lower ids first on a tie; carriers never); contracts still held
    renewed; open units awarded to the free bidders, most experienced first (report order on
    a tie), each to the open task it has most experience in (the lowest task on a tie).
    Returns the replies' tasks (carriers keep theirs) and the nest's demand."""
    n, rows = task.shape[0], ids.shape[0]
    for r in range(rows):
        j = ids[r]
        for t in range(N_TASKS):
            work[j, t] = max(work[j, t], r_work[r, t])
        last_report[j] = step
    supply = np.zeros(N_TASKS, np.int64)
    totals = np.zeros(N_TASKS, np.int64)
    for j in range(n):
        if task[j] >= 0 and expires[j] < step:
            task[j] = NO_TASK  # lapsed
        if task[j] >= 0:
            supply[task[j]] += 1
        for t in range(N_TASKS):
            totals[t] += work[j, t]
    demand = np.empty(N_TASKS)
    demand[0], demand[1], demand[2] = demand_of_totals(initial_0, initial_1, initial_2, grown, float(totals[0]),
                                                       float(totals[1]), float(totals[2]))
    slots = np.empty(N_TASKS, np.int64)
    for t in range(N_TASKS):
        slots[t] = int(np.ceil(max(demand[t], 0.0) - 1e-9))
    for t in range(N_TASKS):
        excess = supply[t] - slots[t]
        if excess <= 0:
            continue
        holders = np.array([ids[r] for r in range(rows) if task[ids[r]] == t and not carrying[r]], np.int64)
        # Least experienced first, then the lower id: a stable sort by id, then by work.
        holders = holders[np.argsort(holders, kind="mergesort")]
        holders = holders[np.argsort(work[holders, t], kind="mergesort")]
        for j in holders[:excess]:
            task[j] = NO_TASK
    live = np.zeros(N_TASKS, np.int64)
    for r in range(rows):
        if task[ids[r]] >= 0:
            expires[ids[r]] = step + contract_steps
    for j in range(n):
        if task[j] >= 0 and expires[j] >= step:
            live[task[j]] += 1
    open_units = slots - live
    bidders = np.array([ids[r] for r in range(rows) if task[ids[r]] < 0 and not carrying[r]], np.int64)
    key = np.empty(bidders.shape[0], np.int64)
    for b in range(bidders.shape[0]):
        # Signed: numba keeps int() of a uint32 unsigned, and minus that wraps.
        key[b] = -max(np.int64(work[bidders[b], 0]), np.int64(work[bidders[b], 1]), np.int64(work[bidders[b], 2]))
    for j in bidders[np.argsort(key, kind="mergesort")]:
        pick, most = -1, np.int64(-1)
        for t in range(N_TASKS):
            if open_units[t] > 0 and np.int64(work[j, t]) > most:
                pick, most = t, np.int64(work[j, t])
        if pick < 0:
            break
        task[j], expires[j] = pick, step + contract_steps
        open_units[pick] -= 1
    out = np.empty(rows, np.int8)
    for r in range(rows):
        out[r] = r_task[r] if carrying[r] else task[ids[r]]
    return out, demand
