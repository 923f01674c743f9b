"""The abstract model of Cornejo et al. (2014): N robots, task demands, binary feedback
from the true deficit, every robot one AITA round per step. No arena, no radio.

Vectorised over the colony, so 10,000 robots x 500 rounds take about a second. A run
reports when the colony converged (the first round after which every task stays within
``max(tolerance_min, tolerance_fraction * d)`` of its demand for ``window`` rounds), the
mean squared deficit after that, and how often robots switched what they do.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from aita_allocators.core.aita import AitaParams, AitaState, aita_step
from aita_allocators.core.confirmed import confirmed_step
from aita_allocators.core.random import CounterRandom, Stream
from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import N_TASKS, NO_TASK, is_working, supply

Demand3 = tuple[float, float, float]


@dataclass(frozen=True)
class ConvergenceParams:
    """What "converged" means."""

    window: int
    tolerance_fraction: float
    tolerance_min: float

    def validate(self, prefix: str) -> None:
        require(self.window >= 1, sub(prefix, "window"), "must be >= 1 round")
        require(self.tolerance_fraction >= 0, sub(prefix, "tolerance_fraction"), "must be >= 0")
        require(self.tolerance_min >= 0, sub(prefix, "tolerance_min"), "must be >= 0")


@dataclass(frozen=True)
class ModelParams:
    """One abstract-model experiment: colony sizes, demands and their changes, seeds."""

    robots: tuple[int, ...]
    demand: Demand3
    rounds: int
    seeds: int
    first_seed: int
    # A demand step: at round step_at the demand becomes demand_after.
    step_at: int | None
    demand_after: Demand3 | None
    # A full schedule instead: (round, demand) pairs, the last one reached applies.
    schedule: tuple[tuple[int, Demand3], ...]
    # Remove this fraction of the workers at round remove_at.
    remove_at: int | None
    remove_fraction: float
    # Act only on two agreeing feedback samples (core/confirmed.py) instead of AITA's one.
    confirmed: bool
    convergence: ConvergenceParams

    def validate(self, prefix: str) -> None:
        require(len(self.robots) > 0 and all(n >= 1 for n in self.robots), sub(prefix, "robots"),
                "must list colony sizes >= 1")
        require(self.rounds >= 1, sub(prefix, "rounds"), "must be >= 1")
        require(self.seeds >= 1, sub(prefix, "seeds"), "must be >= 1")
        require(all(d >= 0 for d in self.demand), sub(prefix, "demand"), "demands must be >= 0")
        require((self.step_at is None) == (self.demand_after is None), sub(prefix, "demand_after"),
                "step_at and demand_after go together")
        require(0.0 <= self.remove_fraction <= 1.0, sub(prefix, "remove_fraction"), "must be in [0, 1]")

    def demand_at(self, round_: int) -> np.ndarray:
        """The demand in force at a round."""
        demand = np.asarray(self.demand, np.float64)
        if self.step_at is not None and self.demand_after is not None and round_ >= self.step_at:
            demand = np.asarray(self.demand_after, np.float64)
        for start, value in self.schedule:
            if round_ >= start:
                demand = np.asarray(value, np.float64)
        return demand

    def events(self) -> list[int]:
        """Rounds at which the colony is disturbed (demand changes, removal)."""
        found = [r for r, _ in self.schedule]
        if self.step_at is not None:
            found.append(self.step_at)
        if self.remove_at is not None:
            found.append(self.remove_at)
        return sorted(set(r for r in found if 0 < r < self.rounds))


@dataclass
class ModelRun:
    """The outcome of one run."""

    robots: int
    seed: int
    converged_at: int | None
    reconverged_after: int | None  # rounds after the last disturbance, if there was one
    steady_cost: float | None  # mean over rounds of sum_t q^2 once (re)converged
    switches_per_robot: float
    deficit: np.ndarray = field(repr=False)  # [rounds, 3], q = d - w
    demand: np.ndarray = field(repr=False)  # [rounds, 3]


def first_stable(within: np.ndarray, start: int, window: int) -> int | None:
    """First round r >= start with ``within[r:r + window]`` all true (None if none)."""
    ok = within[start:].astype(np.int64)
    if ok.size < window:
        return None
    runs = np.convolve(ok, np.ones(window, np.int64), mode="valid")
    hits = np.flatnonzero(runs == window)
    return int(start + hits[0]) if hits.size else None


def run(params: ModelParams, aita: AitaParams, robots: int, seed: int) -> ModelRun:
    """Simulate one colony for ``params.rounds`` rounds."""
    rng = CounterRandom(seed)
    ids = np.arange(robots, dtype=np.int64)
    colony = AitaState.initial(robots, N_TASKS)
    present = np.ones(robots, bool)
    deficits = np.zeros((params.rounds, N_TASKS))
    demands = np.zeros((params.rounds, N_TASKS))
    switches = 0
    doing = np.full(robots, NO_TASK, np.int8)
    last_lack = np.zeros((robots, N_TASKS), bool)
    for r in range(params.rounds):
        if params.remove_at is not None and r == params.remove_at:
            workers = np.flatnonzero(present & is_working(colony.state))
            order = np.argsort(rng.uniform(Stream.MODEL, workers, r)[:, 0], kind="stable")
            present[workers[order[: int(round(params.remove_fraction * workers.size))]]] = False
        demand = params.demand_at(r)
        w = supply(colony.task, colony.state, present)
        q = demand - w
        deficits[r], demands[r] = q, demand
        deficit = np.broadcast_to(q, (robots, N_TASKS))
        if params.confirmed:
            colony, last_lack = confirmed_step(colony, last_lack, deficit, ids, r, rng, aita, present)
        else:
            colony = aita_step(colony, deficit, ids, r, rng, aita, present)
        now = np.where(is_working(colony.state) & present, colony.task, NO_TASK).astype(np.int8)
        switches += int(np.count_nonzero(now != doing))
        doing = now
    tolerance = np.maximum(params.convergence.tolerance_min, params.convergence.tolerance_fraction * demands)
    within = np.asarray((np.abs(deficits) <= tolerance).all(axis=1))
    window = params.convergence.window
    converged = first_stable(within, 0, window)
    events = params.events()
    reconverged = None
    settled_from = converged
    if events:
        again = first_stable(within, events[-1], window)
        reconverged = None if again is None else again - events[-1]
        settled_from = again
    cost = None if settled_from is None else float((deficits[settled_from:] ** 2).sum(axis=1).mean())
    return ModelRun(robots=robots, seed=seed, converged_at=converged, reconverged_after=reconverged,
                    steady_cost=cost, switches_per_robot=switches / robots, deficit=deficits, demand=demands)


def summarise(runs: list[ModelRun], disturbed: bool) -> dict[str, object]:
    """One JSON-ready row for a colony size: medians over seeds (null when most runs did not
    converge). ``disturbed`` adds the re-convergence after the last disturbance."""
    rounds = [r.converged_at for r in runs]
    converged = [r for r in rounds if r is not None]
    majority = len(converged) * 2 > len(runs)
    costs = [r.steady_cost for r in runs if r.steady_cost is not None]
    again = [r.reconverged_after for r in runs if r.reconverged_after is not None]
    row: dict[str, object] = {
        "robots": runs[0].robots,
        "seeds": [r.seed for r in runs],
        "rounds": rounds,
        "rounds_median": float(np.median(converged)) if majority else None,
        "converged_runs": len(converged),
        "steady_cost": float(np.median(costs)) if costs and majority else None,
        "steady_cost_per_task": float(np.median(costs)) / N_TASKS if costs and majority else None,
        "switches_per_robot": float(np.mean([r.switches_per_robot for r in runs])),
        # Whether or not a run converged: the squared deficit over its second half (noise
        # keeps a colony from ever staying within tolerance, yet some settle far closer).
        "late_cost": float(np.median([(r.deficit[r.deficit.shape[0] // 2:] ** 2).sum(axis=1).mean() for r in runs])),
    }
    if disturbed:
        row["reconverge_median"] = float(np.median(again)) if len(again) * 2 > len(runs) else None
    return row
