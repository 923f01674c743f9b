"""The abstract model reproduces the paper's claims (and the printed rule's failure)."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from aita_allocators.core.typed_config import build
from aita_allocators.model.abstract import ModelParams, first_stable, run, summarise
from aita_tools import config_files
from aita_tools.paths import CONFIG_DIR


@pytest.fixture(scope="module")
def model() -> ModelParams:
    return build(ModelParams, config_files.load(CONFIG_DIR / "model.yaml")["model"], "model")


def median_rounds(model, aita, robots, seeds=5, **changes):
    params = replace(model, **changes)
    return summarise([run(params, aita, robots, s) for s in range(seeds)], bool(params.events()))


def test_first_stable_window() -> None:
    within = np.array([1, 1, 0, 1, 1, 1, 0], bool)
    assert first_stable(within, 0, 3) == 3
    assert first_stable(within, 0, 4) is None


def test_convergence_grows_like_the_log_of_the_colony(model, aita_params) -> None:
    sizes = [50, 500, 5000]
    medians = [median_rounds(model, aita_params, n, rounds=200)["rounds_median"] for n in sizes]
    assert all(m is not None for m in medians), medians
    assert medians[0] < medians[2]
    # Log growth: a 100-fold larger colony takes far less than 100-fold (or even 4-fold) longer.
    assert medians[2] < 4 * medians[0]
    assert medians[0] <= 25 and medians[2] <= 60


def test_steady_state_alternates_between_d_minus_1_and_d(model, aita_params) -> None:
    r = run(replace(model, rounds=300), aita_params, 200, 0)
    assert r.converged_at is not None
    tail = r.deficit[r.converged_at + 20:]
    assert set(np.unique(tail)) <= {0.0, 1.0}
    assert 0.3 < r.steady_cost / 3 < 0.9  # about 0.6 per task


def test_lack_at_zero_settles_at_d_to_d_plus_1(model, aita_params) -> None:
    tie = replace(aita_params, feedback=replace(aita_params.feedback, lack_at_zero=True))
    r = run(replace(model, rounds=300), tie, 200, 0)
    tail = r.deficit[r.converged_at + 20:]
    assert set(np.unique(tail)) <= {0.0, -1.0}


def test_the_printed_rule_never_converges(model, aita_params) -> None:
    literal = replace(aita_params, potential_rule="paper_literal")
    row = median_rounds(model, literal, 1000, seeds=3, rounds=300)
    assert row["rounds_median"] is None and row["converged_runs"] == 0


def test_a_demand_step_re_converges(model, aita_params) -> None:
    row = median_rounds(model, aita_params, 1000, rounds=300, step_at=150, demand_after=(20.0, 5.0, 15.0))
    assert row["reconverge_median"] is not None and row["reconverge_median"] <= 60


def test_removing_half_the_workers_recovers(model, aita_params) -> None:
    params = replace(model, rounds=300, remove_at=150, remove_fraction=0.5)
    r = run(params, aita_params, 1000, 1)
    assert r.deficit[150].sum() >= 15  # the removal opened a real deficit ...
    assert r.reconverged_after is not None and r.reconverged_after <= 60  # ... that closes again


def test_noisy_feedback_still_tracks_the_demand(model, aita_params) -> None:
    noisy = replace(aita_params, feedback=replace(aita_params.feedback, kind="sigmoid", lam=0.5))
    r = run(replace(model, rounds=300), noisy, 100, 0)
    tail = r.deficit[100:]
    assert np.all(np.abs(tail.mean(axis=0)) < 2)  # unbiased: the colony tracks the demand ...
    assert np.abs(tail).mean() < 4  # ... within a few robots, never drifting away
