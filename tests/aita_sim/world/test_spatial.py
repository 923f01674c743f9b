"""Spatial hashing finds exactly the pairs a brute-force search finds."""
from __future__ import annotations

import numpy as np
import pytest

from aita_sim.world import spatial
from aita_sim.world.spatial import GridIndex, close_pairs


def brute(points, radius):
    d = np.sqrt(((points[:, None] - points[None]) ** 2).sum(-1))
    i, j = np.nonzero(np.triu(d <= radius, 1))
    return set(zip(i.tolist(), j.tolist()))


@pytest.mark.parametrize("n", [10, 90, 500, 3000])
def test_close_pairs_match_brute_force(n) -> None:
    points = np.random.default_rng(n).uniform(-5, 5, (n, 2))
    i, j, d = close_pairs(points, 0.3)
    assert set(zip(i.tolist(), j.tolist())) == brute(points, 0.3)
    np.testing.assert_allclose(d, np.sqrt(((points[i] - points[j]) ** 2).sum(-1)))


def test_grid_path_is_used_above_the_dense_limit(monkeypatch) -> None:
    monkeypatch.setattr(spatial, "DENSE_LIMIT", 0)
    points = np.random.default_rng(1).uniform(-5, 5, (200, 2))
    i, j, _ = close_pairs(points, 0.5)
    assert set(zip(i.tolist(), j.tolist())) == brute(points, 0.5)


def test_queries_against_other_points_and_negative_coordinates() -> None:
    points = np.array([[-1.01, -1.0], [0.0, 0.0], [2.0, 2.0]])
    q, p, _ = GridIndex(points, 0.2).query(np.array([[-1.1, -1.05], [2.1, 2.0]]), 0.2)
    assert sorted(zip(q.tolist(), p.tolist())) == [(0, 0), (1, 2)]
    with pytest.raises(ValueError):
        GridIndex(points, 0.1).query(points, 0.2)
