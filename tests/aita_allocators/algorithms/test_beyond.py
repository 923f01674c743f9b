"""The allocators beyond the thesis: CBAA's consensus, the nest auction's contracts, DAITA's
variants. Each settles near the demand in a gossiping swarm without an arena."""
from __future__ import annotations

import numpy as np
import pytest

from aita_allocators.algorithms.information_centre import Reports
from aita_allocators.core.interface import Inbox
from aita_allocators.core.vocabulary import State


def settle(alloc, observe, robots: int, steps: int, seed: int = 0) -> tuple[np.ndarray, list[np.ndarray]]:
    """Run a swarm where each robot hears one random other per step; returns the mean number
    of robots working per task over the second half, and the tasks per step."""
    ids = np.arange(robots)
    state = alloc.initial_state(ids)
    rng = np.random.default_rng(seed)
    counts, tasks = [], []
    for step in range(steps):
        packets = alloc.packets(state)
        partner = (ids + rng.integers(1, robots, robots)) % robots
        state, decision = alloc.step(state, observe(step, ids, inbox=Inbox(partner, packets)))
        working = decision.state >= State.TEMP_WORKER
        tasks.append(np.where(working, decision.task, -1))
        if step >= steps // 2:
            counts.append(np.bincount(decision.task[working], minlength=3))
    return np.mean(counts, axis=0), tasks


@pytest.mark.parametrize("name", ["cbaa", "daita_sigmoid", "daita_confirmed", "daita_plus"])
def test_gossiping_allocators_settle_near_the_demand(make_allocator, observe, name: str) -> None:
    extra = {"idle_random": False} if name == "daita_plus" else {}
    alloc = make_allocator(name, 40, demand=(10.0, 5.0, 3.0), **extra)
    mean, _ = settle(alloc, observe, 40, 600)
    assert np.all(np.abs(mean - np.array([10, 5, 3])) <= 2.0), (name, mean)


def test_cbaa_never_fills_a_task_beyond_its_slots_once_settled(make_allocator, observe) -> None:
    alloc = make_allocator("cbaa", 30, demand=(6.0, 4.0, 2.0))
    _, tasks = settle(alloc, observe, 30, 500)
    late = np.array([np.bincount(t[t >= 0], minlength=3) for t in tasks[-100:]])
    assert (late <= np.array([6, 4, 2])).all(), late.max(axis=0)
    # And the slots are used: the settled swarm fills every unit of demand.
    assert (late.mean(axis=0) >= np.array([5, 3, 1.5])).all()


def test_confirmed_feedback_switches_less_than_plain_daita(make_allocator, observe) -> None:
    def switches(name: str) -> int:
        _, tasks = settle(make_allocator(name, 40, demand=(10.0, 5.0, 3.0)), observe, 40, 600)
        t = np.array(tasks)
        return int((t[1:] != t[:-1]).sum())

    assert switches("daita_confirmed") < switches("daita_sigmoid")


def test_daita_plus_idlers_take_a_task_when_everything_is_satisfied(make_allocator, observe) -> None:
    busy = make_allocator("daita_plus", 20, demand=(0.0, 0.0, 0.0), idle_random=True, reassign_every=None)
    lazy = make_allocator("daita_plus", 20, demand=(0.0, 0.0, 0.0), idle_random=False, reassign_every=None)
    assert settle(busy, observe, 20, 60)[0].sum() > 0
    assert settle(lazy, observe, 20, 60)[0].sum() == 0


def reports(step: int, ids, work=None, carrying=None) -> Reports:
    ids = np.asarray(ids, np.int64)
    n = ids.shape[0]
    return Reports(step=step, robot_ids=ids, task=np.full(n, -1, np.int8), state=np.zeros(n, np.int8),
                   potential=np.zeros((n, 3), np.int16),
                   work=np.zeros((n, 3), np.uint32) if work is None else np.asarray(work, np.uint32),
                   carrying=np.zeros(n, bool) if carrying is None else np.asarray(carrying, bool))


def auction_centre(default_config, robots: int, initial: list[float]):
    """A nest auction's centre for ``robots`` robots and a fixed demand."""
    from aita_allocators.algorithms import create_information_centre
    from aita_allocators.core.interface import Context
    from aita_allocators.core.random import CounterRandom
    from aita_sim.config import experiment_from_mapping

    data = {**default_config, "run": {**default_config["run"], "allocator": "nest_auction", "robots": robots}}
    data["demand"] = {**data["demand"], "initial": initial, "increase": 0.0}
    exp = experiment_from_mapping(data)
    centre = create_information_centre("nest_auction", exp.allocator_params,
                                       Context(roster=robots, demand=exp.demand, gone_after=1000, rng=CounterRandom(0)))
    return centre, exp


def test_the_most_experienced_bidder_wins_a_scarce_unit(default_config) -> None:
    """One forage unit open, three bidders: the one with the most deliveries gets it, not the
    one without any (the others take the processing units their forages made)."""
    centre, _ = auction_centre(default_config, 3, [8.0, 0.0, 0.0])
    # 7 forages delivered: foraging demand 8 - 7 = 1 unit, processing 7.
    replies = centre.handle(reports(10, [0, 1, 2], work=[[0, 0, 0], [5, 0, 0], [2, 0, 0]]))
    assert list(replies.task) == [1, 0, 1]


def test_the_nest_auction_awards_units_renews_and_lets_contracts_lapse(default_config) -> None:
    information_centre, exp = auction_centre(default_config, 10, [3.0, 0.0, 0.0])
    first = information_centre.handle(reports(10, range(10)))
    assert (first.task == 0).sum() == 3 and (first.task[first.task != 0] == -1).all()
    winners = first.robot_ids[first.task == 0]
    # Renewal keeps the units with their holders; a fresh bidder finds none open.
    again = information_centre.handle(reports(20, winners))
    assert (again.task == 0).all()
    assert information_centre.handle(reports(21, [int(np.setdiff1d(np.arange(10), winners)[0])])).task[0] == -1
    # Contracts not renewed lapse: later bidders win the units back.
    late = 21 + exp.allocator_params.contract_steps + 1
    others = np.setdiff1d(np.arange(10), winners)
    after = information_centre.handle(reports(late, others))
    assert (after.task == 0).sum() == 3
