"""RND, GTA (herd and sequential), PSI and response threshold."""
from __future__ import annotations

import numpy as np
import pytest

from aita_allocators.algorithms.gta import sequential_greedy
from aita_allocators.algorithms.psi import map_neighbour, psi_demand
from aita_allocators.core.interface import Inbox


def gossip(alloc, observe, robots, steps, seed=0, carrying=None):
    ids = np.arange(robots)
    state = alloc.initial_state(ids)
    rng = np.random.default_rng(seed)
    history = []
    for step in range(steps):
        partner = (ids + rng.integers(1, robots, robots)) % robots
        carry = None if carrying is None else carrying(step)
        state, decision = alloc.step(state, observe(step, ids, carrying=carry,
                                                    inbox=Inbox(partner, alloc.packets(state))))
        history.append(decision)
    return state, history


def test_rnd_draws_a_task_every_period_and_not_while_carrying(make_allocator, observe) -> None:
    alloc = make_allocator("rnd", 300, period=10)
    ids = np.arange(300)
    state = alloc.initial_state(ids)
    state, first = alloc.step(state, observe(0, ids))
    assert (first.task >= 0).all()
    assert np.all(np.abs(np.bincount(first.task, minlength=3) - 100) < 35)
    for step in range(1, 10):
        state, d = alloc.step(state, observe(step, ids))
        np.testing.assert_array_equal(d.task, first.task)
    carry = np.zeros(300, bool)
    carry[:150] = True
    state, again = alloc.step(state, observe(10, ids, carrying=carry))
    np.testing.assert_array_equal(again.task[:150], first.task[:150])
    assert (again.task[150:] != first.task[150:]).any()
    assert not alloc.packets(state).sender.size  # RND does not talk


def test_gta_herd_sends_every_free_robot_to_the_largest_demand(make_allocator, observe) -> None:
    alloc = make_allocator("gta", 20, demand=(3.0, 9.0, 1.0), variant="herd")
    _, history = gossip(alloc, observe, 20, 5)
    assert (history[-1].task == 1).all()


def test_sequential_greedy_fills_residual_deficits_one_by_one() -> None:
    residual = np.array([[2.0, 1.0, 0.0]] * 5)
    tasks = sequential_greedy(residual, np.arange(5))
    assert list(tasks) == [0, 0, 1, -1, -1]  # 0 (2->1), 0 tie->lowest (1->0), 1, then nothing left


def test_gta_sequential_matches_the_demand(make_allocator, observe) -> None:
    alloc = make_allocator("gta", 20, demand=(6.0, 3.0, 2.0), variant="sequential")
    _, history = gossip(alloc, observe, 20, 30)
    counts = np.bincount(history[-1].task[history[-1].task >= 0], minlength=3)
    assert list(counts) == [6, 3, 2]


def test_psi_demand_mapping() -> None:
    mapped = psi_demand(np.array([[23.0, 132.0, 12.0], [0.0, 1.0, 0.5], [-4.0, 40.0, 20.0]]), 20)
    np.testing.assert_array_equal(mapped, [[4, 20, 2], [1, 1, 1], [1, 20, 10]])


def test_psi_neighbours_in_more_demanded_tasks_look_farther(make_allocator) -> None:
    c = make_allocator("psi", 2).params.constants
    width = (c.x_max - c.x_min) / 3
    weights = np.array([[1.0, 2.0, 1.0]])
    x_other = np.array([width + 10.0])  # 10 into interval 1
    mapped = map_neighbour(x_other, np.array([0]), np.array([1]), weights, c)
    assert mapped[0] == pytest.approx(width + 20.0)
    same = map_neighbour(x_other, np.array([1]), np.array([1]), weights, c)
    assert same[0] == pytest.approx(x_other[0])
    below = map_neighbour(np.array([width - 10.0]), np.array([1]), np.array([0]), weights, c)
    assert below[0] == pytest.approx(width - 5.0)  # a less demanded task looks closer


def _psi_counts(make_allocator, observe, preset, steps, seed):
    alloc = make_allocator("psi", 40, demand=(10.0, 20.0, 10.0), preset=preset, seed=seed)
    _, history = gossip(alloc, observe, 40, steps, seed=seed)
    return np.mean([np.bincount(d.task, minlength=3) for d in history[steps // 2:]], axis=0)


def test_psi_author_constants_divide_40_robots_10_20_10(make_allocator, observe) -> None:
    counts = np.mean([_psi_counts(make_allocator, observe, "author", 12000, seed) for seed in (0, 1)], axis=0)
    assert np.all(np.abs(counts - np.array([10, 20, 10])) <= 2.5), counts


def test_psi_thesis_constants_favour_the_demanded_task(make_allocator, observe) -> None:
    # The thesis' constants forget (phi = 7.5 per step) faster than a robot hears each of its
    # 39 neighbours again, so its split is blunter than the author's; still, the doubly
    # demanded task gets clearly the most robots.
    counts = _psi_counts(make_allocator, observe, "thesis", 3000, 0)
    assert counts[1] > 1.2 * max(counts[0], counts[2]), counts
    assert counts.sum() == 40


def test_psi_never_switches_while_carrying(make_allocator, observe) -> None:
    alloc = make_allocator("psi", 10, demand=(1.0, 20.0, 1.0))
    carry = np.zeros(10, bool)
    carry[:5] = True
    _, history = gossip(alloc, observe, 10, 200, carrying=lambda step: carry if step >= 1 else None)
    for d in history[1:]:
        np.testing.assert_array_equal(d.task[:5], history[1].task[:5])


@pytest.mark.parametrize("thresholds", ["fixed", "reinforced"])
def test_response_threshold_engages_where_deficit_is(make_allocator, observe, thresholds) -> None:
    alloc = make_allocator("threshold", 30, demand=(0.0, 12.0, 0.0), thresholds=thresholds, p_quit=0.01)
    _, history = gossip(alloc, observe, 30, 600)
    counts = np.mean([np.bincount(d.task[d.task >= 0], minlength=3) for d in history[-200:]], axis=0)
    assert counts[0] == 0 and counts[2] == 0
    assert 6 <= counts[1] <= 14, counts


def test_reinforced_thresholds_drop_on_the_task_worked(make_allocator, observe) -> None:
    alloc = make_allocator("threshold", 10, demand=(0.0, 50.0, 0.0), thresholds="reinforced", p_quit=0.0)
    state, history = gossip(alloc, observe, 10, 300)
    workers = history[-1].task == 1
    assert workers.any()
    assert (state.theta[workers, 1] < state.theta[workers, 0]).all()
