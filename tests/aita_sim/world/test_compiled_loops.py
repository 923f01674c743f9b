"""The compiled world loops: neighbour pairs, areas and drops agree with plain numpy."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aita_sim.world import cells, geometry
from aita_sim.world.arena import Arena
from aita_sim.world.spatial import close_pairs as numpy_close_pairs


def pairs(i: np.ndarray, j: np.ndarray) -> set[tuple[int, int]]:
    return {(min(a, b), max(a, b)) for a, b in zip(i.tolist(), j.tolist())}


@pytest.mark.parametrize("n", [5, 64, 65, 400, 3000])
def test_close_pairs_match_the_numpy_search_on_both_paths(n: int) -> None:
    points = np.random.default_rng(n).uniform(-5, 5, (n, 2))
    members = np.arange(n)
    i, j, d = cells.close_pairs(points, members, 0.3, 5.0, 5.0)
    ri, rj, _ = numpy_close_pairs(points, 0.3)
    assert pairs(i, j) == pairs(ri, rj)
    np.testing.assert_allclose(d, np.sqrt(((points[i] - points[j]) ** 2).sum(-1)))


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 200), st.floats(0.01, 2.0), st.integers(0, 2**31))
def test_close_pairs_of_a_subset_only_pair_members(n: int, radius: float, seed: int) -> None:
    rng = np.random.default_rng(seed)
    points = rng.uniform(-3, 3, (n, 2))
    members = np.flatnonzero(rng.random(n) < 0.7)
    i, j, _ = cells.close_pairs(points, members, radius, 3.0, 3.0)
    ri, rj, _ = numpy_close_pairs(points[members], radius)
    assert pairs(i, j) == pairs(members[ri], members[rj])


def test_areas_match_the_arena(experiment) -> None:
    arena = Arena.from_params(experiment().world.arena)
    points = np.random.default_rng(0).uniform([-5, -3.5], [5, 3.5], (5000, 2))
    expected = np.zeros(5000, np.uint8)
    for code in (1, 2, 3):
        x0, y0, x1, y1 = arena.areas[code]
        expected[(points[:, 0] >= x0) & (points[:, 0] <= x1) & (points[:, 1] >= y0) & (points[:, 1] <= y1)] = code
    assert (geometry.areas_of(points, arena.areas) == expected).all()
    assert set(np.unique(expected)) == {0, 1, 2, 3}


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 120), st.integers(0, 3000), st.integers(0, 2**31))
def test_the_tally_is_what_numpy_counts(n: int, m: int, seed: int) -> None:
    from aita_allocators.core.vocabulary import is_working
    from aita_sim.world import kernel
    from aita_sim.world.resources import PROCESSED

    rng = np.random.default_rng(seed)
    active, failed = rng.random(n) < 0.9, rng.random(n) < 0.1
    task = rng.integers(-1, 3, n).astype(np.int8)
    state = rng.integers(0, 5, n).astype(np.int8)
    work = rng.integers(0, 2**20, (n, 3)).astype(np.uint32)
    stage = rng.integers(0, 4, m).astype(np.uint8)
    supply, processed, total = kernel.tally(active, failed, task, state, work, stage, PROCESSED)
    working = active & ~failed & is_working(state) & (task >= 0)
    np.testing.assert_array_equal(supply, np.bincount(task[working], minlength=3)[:3])
    assert processed == np.count_nonzero(stage == PROCESSED)
    np.testing.assert_array_equal(total, work.sum(axis=0, dtype=np.int64))
    assert supply.dtype == total.dtype == np.int64


def test_a_crowd_keeps_its_cells_small() -> None:
    """Half of 1,000 robots packed into 2 m x 2 m of a 50 m x 35 m arena (a big swarm home at
    its nest): a cell of the list holds a few of them, so a query walks tens, not hundreds."""
    rng = np.random.default_rng(0)
    points = np.concatenate([rng.uniform(-1, 1, (500, 2)), rng.uniform((-25, -17.5), (25, 17.5), (500, 2))])
    head, nxt, _, _, _, _ = cells.cell_list(points, np.arange(1000), 0.112, 25.0, 17.5)
    longest = 0
    for first in head[head >= 0]:
        length, row = 0, first
        while row >= 0:
            length, row = length + 1, nxt[row]
        longest = max(longest, length)
    assert longest <= 40  # one cell per robot put ~200 of the crowd in one
