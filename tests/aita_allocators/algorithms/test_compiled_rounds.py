"""The compiled rounds equal the array form of each algorithm, bit for bit."""
from __future__ import annotations

import numpy as np
import pytest

from aita_allocators.algorithms.psi import PsiPreset, _act, _tasks_of, map_neighbour, psi_demand
from aita_allocators.core.vocabulary import N_TASKS

PRESET = PsiPreset(x_min=0.0, x_max=300.0, delta=1.0, phi=0.5)


def psi_round_as_arrays(x, x_low, x_high, free, has_packet, x_heard, task_heard, demand, u_move, levels, c):
    """PSI's round as array expressions (psi_demand, map_neighbour): the reference."""
    width = (c.x_max - c.x_min) / N_TASKS

    def task_of(v):
        return np.clip(((v - c.x_min) // width).astype(np.int64), 0, N_TASKS - 1).astype(np.int8)

    weights = psi_demand(demand, levels)
    task_now = task_of(x)
    x, x_low, x_high = x.copy(), x_low.copy(), x_high.copy()
    use = free[has_packet]
    heard = np.flatnonzero(has_packet)[use]
    if heard.size:
        x_other = x_heard[use]
        task_other = np.where(task_heard[use] < 0, task_of(x_other), task_heard[use])
        mapped = map_neighbour(x_other, task_now[heard].astype(np.int64), task_other, weights[heard], c)
        mine = x[heard]
        lower = (mapped <= mine) & (mapped > x_low[heard])
        upper = (mapped > mine) & (mapped < x_high[heard])
        x_low[heard] = np.where(lower, mapped, x_low[heard])
        x_high[heard] = np.where(upper, mapped, x_high[heard])
    gap_low = (x - x_low) * np.where(x_low <= c.x_min, 2.0, 1.0)
    gap_high = (x_high - x) * np.where(x_high >= c.x_max, 2.0, 1.0)
    jitter = (2.0 * u_move - 1.0) * c.delta
    move = np.where(gap_low < gap_high, c.delta, np.where(gap_high < gap_low, -c.delta, jitter))
    x = np.where(free, np.clip(x + move, c.x_min, c.x_max), x)
    x_low = np.where(free, np.maximum(x_low - c.phi, c.x_min), x_low)
    x_high = np.where(free, np.minimum(x_high + c.phi, c.x_max), x_high)
    return x, x_low, x_high


@pytest.mark.parametrize("seed", range(6))
def test_the_compiled_psi_round_equals_the_array_form(seed: int) -> None:
    rng = np.random.default_rng(seed)
    c = PRESET
    for _ in range(100):
        b = int(rng.integers(1, 25))
        x = rng.uniform(c.x_min, c.x_max, b)
        # Ages on interval edges too, where the floor division decides the task.
        x[rng.random(b) < 0.2] = rng.choice([0.0, 100.0, 200.0, 300.0])
        x_low = np.maximum(x - rng.uniform(0, 80, b), c.x_min)
        x_high = np.minimum(x + rng.uniform(0, 80, b), c.x_max)
        x_low[rng.random(b) < 0.2] = c.x_min
        free, has_packet = rng.random(b) < 0.8, rng.random(b) < 0.6
        heard = int(has_packet.sum())
        x_heard = rng.uniform(c.x_min, c.x_max, heard)
        task_heard = rng.integers(-1, 3, heard)
        demand = rng.uniform(-5, 60, (b, 3))
        demand[rng.random((b, 3)) < 0.2] = rng.choice([0.0, 1.0, 0.5])
        u = rng.random(b)
        got = _act(x, x_low, x_high, free, has_packet, x_heard, task_heard, demand, u, 20, c.x_min, c.x_max,
                   c.delta, c.phi)
        want = psi_round_as_arrays(x, x_low, x_high, free, has_packet, x_heard, task_heard, demand, u, 20, c)
        for g, w in zip(got, want):
            np.testing.assert_array_equal(g, w)


def test_the_compiled_interval_of_an_age_is_numpys_floor_division() -> None:
    width = (PRESET.x_max - PRESET.x_min) / N_TASKS
    x = np.concatenate([np.linspace(-1, 301, 10_001), [0.0, 100.0, 200.0, 300.0, 99.99999999999999, 1e-300]])
    expected = np.clip(((x - PRESET.x_min) // width).astype(np.int64), 0, N_TASKS - 1).astype(np.int8)
    np.testing.assert_array_equal(_tasks_of(x, PRESET.x_min, PRESET.x_max), expected)


def threshold_round_as_arrays(task, theta_all, deficit, free, considered, u_engage, u_quit, p_quit, reinforced,
                              learn, forget, theta_min, theta_max):
    """The response-threshold round as array expressions: the reference."""
    stimulus = np.maximum(deficit, 0.0)
    rows = np.arange(task.shape[0])
    s = stimulus[rows, considered]
    theta = theta_all[rows, considered]
    denominator = s * s + theta * theta
    p_engage = np.where(denominator > 0, s * s / np.where(denominator > 0, denominator, 1.0), 0.0)
    engage = free & (task < 0) & (u_engage < p_engage)
    quit_ = free & (task >= 0) & (u_quit < p_quit)
    new_task = np.where(engage, considered, np.where(quit_, -1, task)).astype(np.int8)
    if reinforced:
        worked = np.zeros_like(theta_all, dtype=bool)
        working = new_task >= 0
        worked[rows[working], new_task[working]] = True
        theta_all = np.clip(np.where(worked, theta_all - learn, theta_all + forget), theta_min, theta_max)
    return new_task, theta_all


@pytest.mark.parametrize("reinforced", [False, True])
def test_the_compiled_threshold_round_equals_the_array_form(reinforced: bool) -> None:
    from aita_allocators.algorithms.threshold import _act as threshold_act

    rng = np.random.default_rng(11)
    for _ in range(200):
        b = int(rng.integers(1, 25))
        task = rng.integers(-1, 3, b).astype(np.int8)
        theta = rng.uniform(0, 10, (b, 3))
        theta[rng.random((b, 3)) < 0.1] = 0.0
        deficit = rng.uniform(-5, 5, (b, 3))
        deficit[rng.random((b, 3)) < 0.1] = 0.0
        args = (task, theta, deficit, rng.random(b) < 0.8, rng.integers(0, 3, b), rng.random(b), rng.random(b), 0.2,
                reinforced, 0.5, 0.1, 1.0, 8.0)
        for g, w in zip(threshold_act(*args), threshold_round_as_arrays(*args)):
            np.testing.assert_array_equal(g, w)
            assert g.dtype == w.dtype


def test_the_threshold_round_draws_as_the_run_generator_does() -> None:
    """The compiled round's own draws are CounterRandom's (integers for the considered task,
    uniforms for the engage and quit coins), robot by robot."""
    from aita_allocators.algorithms.threshold import _act as threshold_act
    from aita_allocators.algorithms.threshold import _drawn_act
    from aita_allocators.core.random import CounterRandom, Stream

    generator, rng = CounterRandom(4), np.random.default_rng(12)
    for step in range(200):
        b = int(rng.integers(1, 25))
        robots = rng.choice(500, b, replace=False).astype(np.int64)
        task = rng.integers(-1, 3, b).astype(np.int8)
        theta, deficit, free = rng.uniform(0, 10, (b, 3)), rng.uniform(-5, 5, (b, 3)), rng.random(b) < 0.8
        rest = (0.3, True, 0.5, 0.1, 1.0, 8.0)
        got = _drawn_act(generator.seed_key, robots, step, task, theta, deficit, free, *rest)
        considered = generator.integers(Stream.THRESHOLD_TASK, robots, step, 3)[:, 0]
        want = threshold_act(task, theta, deficit, free, considered,
                             generator.uniform(Stream.THRESHOLD_ENGAGE, robots, step)[:, 0],
                             generator.uniform(Stream.THRESHOLD_QUIT, robots, step)[:, 0], *rest)
        for g, w in zip(got, want):
            np.testing.assert_array_equal(g, w)


def test_the_psi_round_draws_its_move_coins_as_the_run_generator_does() -> None:
    from aita_allocators.algorithms.psi import _drawn_act
    from aita_allocators.core.random import CounterRandom, Stream

    generator, rng, c = CounterRandom(9), np.random.default_rng(13), PRESET
    for step in range(100):
        b = int(rng.integers(1, 25))
        robots = rng.choice(500, b, replace=False).astype(np.int64)
        x = rng.uniform(c.x_min, c.x_max, b)
        # Equal gaps on both sides: the move is the coin's.
        x_low, x_high = np.maximum(x - 10.0, c.x_min), np.minimum(x + 10.0, c.x_max)
        free, has_packet = rng.random(b) < 0.8, np.zeros(b, bool)
        rest = (np.zeros(0), np.zeros(0, np.int64), rng.uniform(0, 60, (b, 3)), 20, c.x_min, c.x_max, c.delta, c.phi)
        got = _drawn_act(generator.seed_key, robots, step, x, x_low, x_high, free, has_packet, *rest)
        want = _act(x, x_low, x_high, free, has_packet, rest[0], rest[1], rest[2],
                    generator.uniform(Stream.PSI_MOVE, robots, step)[:, 0], *rest[3:])
        for g, w in zip(got, want):
            np.testing.assert_array_equal(g, w)


def auction_as_arrays(ids, r_work, r_task, carrying, step, contract_steps, task, expires, work, last_report,
                      demand_of):
    """The nest auction's step as array expressions: the reference (``demand_of`` maps the
    total work to the demand)."""
    from aita_allocators.core.vocabulary import NO_TASK

    work[ids] = np.maximum(work[ids], r_work)
    last_report[ids] = step
    task[~((task >= 0) & (expires >= step))] = NO_TASK
    live = (task >= 0) & (expires >= step)
    supply = np.bincount(task[live], minlength=N_TASKS)[:N_TASKS]
    demand = demand_of(work.sum(axis=0, dtype=np.int64))
    slots = np.ceil(np.maximum(demand, 0.0) - 1e-9).astype(np.int64)
    for t in range(N_TASKS):
        excess = int(supply[t] - slots[t])
        holders = ids[(task[ids] == t) & ~carrying]
        if excess > 0 and holders.size:
            order = np.lexsort((holders, work[holders, t]))
            task[holders[order[:excess]]] = NO_TASK
    held = task[ids] >= 0
    expires[ids[held]] = step + contract_steps
    open_units = slots - np.bincount(task[(task >= 0) & (expires >= step)], minlength=N_TASKS)[:N_TASKS]
    bidders = ids[(task[ids] < 0) & ~carrying]
    # Most experienced first (as signed numbers: minus a uint32 would wrap and put the bidders
    # without experience first).
    for robot in bidders[np.argsort(-work[bidders].max(axis=1).astype(np.int64), kind="stable")]:
        candidates = np.flatnonzero(open_units > 0)
        if candidates.size == 0:
            break
        t = int(candidates[np.argmax(work[robot, candidates])])
        task[robot], expires[robot] = t, step + contract_steps
        open_units[t] -= 1
    return np.where(carrying, r_task, task[ids]).astype(np.int8), demand


@pytest.mark.parametrize("seed", range(4))
def test_the_compiled_nest_auction_equals_the_array_form(seed: int) -> None:
    from aita_allocators.algorithms.nest_auction import _auction
    from aita_allocators.core.demand import demand_of_totals

    rng = np.random.default_rng(seed)
    n, contract_steps, released, awarded = 30, 40, 0, 0
    mine = [np.full(n, -1, np.int8), np.full(n, -1, np.int64), np.zeros((n, N_TASKS), np.uint32),
            np.full(n, -1, np.int64)]
    theirs = [a.copy() for a in mine]
    for step in range(0, 3000, 7):
        ids = rng.choice(n, int(rng.integers(0, n)), replace=False).astype(np.int64)
        # A third of the robots never deliver anything: bidders without experience too.
        delivered = rng.integers(0, 4, (ids.size, N_TASKS)).astype(np.uint32) * (step // 100) * (ids[:, None] % 3 > 0)
        r_work = np.maximum(mine[2][ids], delivered.astype(np.uint32))
        r_task = rng.integers(-1, 3, ids.size).astype(np.int8)
        carrying = rng.random(ids.size) < 0.2
        # Demand that rises and falls, so contracts are awarded, renewed and released.
        grown = float(theirs[2][:, 0].sum(dtype=np.int64) + rng.integers(-10, 20))
        held_before = int((theirs[0] >= 0).sum())
        got = _auction(ids, r_work, r_task, carrying, step, contract_steps, *mine, 5.0, 0.0, 0.0, grown)
        want = auction_as_arrays(ids, r_work.copy(), r_task, carrying, step, contract_steps, *theirs,
                                 lambda w, g=grown: np.array(demand_of_totals(5.0, 0.0, 0.0, g, *map(float, w))))
        held_after = int((theirs[0] >= 0).sum())
        released += max(held_before - held_after, 0)
        awarded += max(held_after - held_before, 0)
        np.testing.assert_array_equal(got[0], want[0])
        np.testing.assert_array_equal(got[1], want[1])
        for a, b in zip(mine, theirs):
            np.testing.assert_array_equal(a, b)
    assert released > 0 and awarded > 0  # contracts were both won and given up
