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

import numpy as np

from aita_allocators.algorithms.caita import Caita, CaitaParams
from aita_allocators.algorithms.information_centre import CentreView, Replies, Reports
from aita_allocators.core.demand import demand_from_work
from aita_allocators.core.interface import Context
from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import N_TASKS, NO_TASK, State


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
        """Renew, release or award contracts for this step's reporters."""
        step, ids = reports.step, np.asarray(reports.robot_ids, np.int64)
        self.work[ids] = np.maximum(self.work[ids], np.asarray(reports.work, np.uint32))
        self.last_report[ids] = step
        self.task[~self._live(step)] = NO_TASK  # lapsed contracts
        view = self.view(step)
        slots = np.ceil(np.maximum(view.demand, 0.0) - 1e-9).astype(np.int64)
        carrying = np.asarray(reports.carrying, bool)
        # Release: holders of over-subscribed tasks, least experienced first (not while carrying).
        for t in range(N_TASKS):
            excess = int(view.supply[t] - slots[t])
            holders = ids[(self.task[ids] == t) & ~carrying]
            if excess > 0 and holders.size:
                order = np.lexsort((holders, self.work[holders, t]))
                self.task[holders[order[:excess]]] = NO_TASK
        # Renew the contracts still held.
        held = self.task[ids] >= 0
        self.expires[ids[held]] = step + self.params.contract_steps
        # Award open units to bidders, highest experience first.
        open_units = slots - np.bincount(self.task[self._live(step)], minlength=N_TASKS)[:N_TASKS]
        bidders = ids[(self.task[ids] < 0) & ~carrying]
        for robot in bidders[np.argsort(-self.work[bidders].max(axis=1), kind="stable")]:
            candidates = np.flatnonzero(open_units > 0)
            if candidates.size == 0:
                break
            t = int(candidates[np.argmax(self.work[robot, candidates])])
            self.task[robot], self.expires[robot] = t, step + self.params.contract_steps
            open_units[t] -= 1
        task = self.task[ids].copy()
        # Carriers keep what they do; everyone else gets the contract's task (or rest).
        task = np.where(carrying, reports.task, task).astype(np.int8)
        state = np.where(task >= 0, int(State.CORE_WORKER), int(State.RESTING)).astype(np.int8)
        return Replies(robot_ids=ids, task=task, state=state, potential=np.zeros((ids.shape[0], N_TASKS), np.int16),
                       demand=np.repeat(view.demand[None, :], ids.shape[0], axis=0))

