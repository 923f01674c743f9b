"""CBAA's compiled round equals its array form (the reference below), bit for bit."""
from __future__ import annotations

import numpy as np
import pytest

from aita_allocators.algorithms.cbaa import _round
from aita_allocators.core.vocabulary import FIRST_WORKING_STATE, N_TASKS, NO_TASK, State, is_working


def bids(work: np.ndarray, holding: np.ndarray, roster: int, stickiness: float) -> np.ndarray:
    """[..., N, T] bid of every robot for every task: delivered units there, the holder's
    stickiness, and a tie-break that prefers higher ids (unique per robot)."""
    ids = np.arange(roster)
    held = (holding[..., None] == np.arange(N_TASKS)) & (holding[..., None] >= 0)
    return work.astype(np.float64) + stickiness * held + ids[:, None] / (roster + 1.0) * 1e-3


def round_as_arrays(robot_ids, demand, task, state, work, heard, step, gone_after, stickiness, roster):
    """One consensus + auction round as array expressions over [B, N, 3]."""
    n = roster
    batch = np.arange(robot_ids.shape[0])
    me = robot_ids
    slots = np.ceil(np.maximum(demand, 0.0) - 1e-9)  # [B, T]
    counted = (heard >= 0) & (step - heard <= gone_after)
    holding = np.where(counted & is_working(state), task, NO_TASK)  # [B, N]
    bid = bids(work, holding, n, stickiness)  # [B, N, T]
    holds = holding[..., None] == np.arange(N_TASKS)  # [B, N, T]
    my_bid = bid[batch, me]  # [B, T]
    my_task = holding[batch, me]
    others = holds.copy()
    others[batch, me] = False
    better = (others & (bid > my_bid[:, None, :])).sum(axis=1)  # [B, T]
    holders = others.sum(axis=1)  # [B, T]
    keeps = (my_task >= 0) & (better[batch, np.clip(my_task, 0, None)] < slots[batch, np.clip(my_task, 0, None)])
    winnable = (holders < slots) | (better < slots)
    free_slots = slots - holders
    score = np.where(winnable, free_slots * 1e6 + my_bid, -np.inf)
    choice = np.argmax(score, axis=1)
    bidding = np.isfinite(score[batch, choice])
    return np.where(keeps, my_task, np.where(bidding, choice, NO_TASK)).astype(np.int8)


@pytest.mark.parametrize("seed", range(8))
def test_the_compiled_cbaa_round_equals_the_array_form(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(60):
        roster = int(rng.integers(1, 30))
        b = int(rng.integers(1, roster + 1))
        ids = np.sort(rng.choice(roster, b, replace=False)).astype(np.int64)
        task = rng.integers(NO_TASK, N_TASKS, (b, roster)).astype(np.int8)
        state = rng.integers(0, int(State.CORE_WORKER) + 1, (b, roster)).astype(np.int8)
        # Few distinct work counts, so that bids tie but for the stickiness and the id.
        work = rng.integers(0, 4, (b, roster, N_TASKS)).astype(np.uint32)
        heard = rng.integers(-1, 60, (b, roster)).astype(np.int64)
        demand = rng.choice([-1.0, 0.0, 0.5, 1.0, 2.0, 3.0, 7.3], (b, N_TASKS))
        step, gone_after, stickiness = 60, int(rng.integers(0, 60)), float(rng.choice([0.0, 1.0, 2.0]))
        expected = round_as_arrays(ids, demand, task, state, work, heard, step, gone_after, stickiness, roster)
        got = _round(ids, demand, task, state, work, heard, step, gone_after, stickiness, roster, FIRST_WORKING_STATE)
        np.testing.assert_array_equal(got, expected)
