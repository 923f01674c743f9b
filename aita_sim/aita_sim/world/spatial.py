"""Neighbour queries by spatial hashing: cost grows with the number of points, not its square.

Points are binned into square cells; a query only looks at the 3 x 3 cells around it.
Cells are kept as sorted integer keys (no dense grid), so huge sparse arenas cost nothing.
"""
from __future__ import annotations

import numpy as np

_OFFSETS = np.array([(dx, dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1)], np.int64)
_SPAN = np.int64(1 << 21)  # cells per axis the key can address (2 million)


def _keys(cells: np.ndarray) -> np.ndarray:
    return (cells[..., 0] + _SPAN // 2) * _SPAN + (cells[..., 1] + _SPAN // 2)


class GridIndex:
    """A static index of 2-D points for radius queries up to ``cell`` metres."""

    def __init__(self, points: np.ndarray, cell: float) -> None:
        self.points = np.asarray(points, np.float64)
        self.cell = float(cell)
        keys = _keys(np.floor(self.points / self.cell).astype(np.int64))
        self.order = np.argsort(keys, kind="stable")
        self.sorted_keys = keys[self.order]

    def query(self, centres: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every (query index, point index, distance) with distance <= radius (radius <= cell)."""
        if radius > self.cell + 1e-12:
            raise ValueError(f"radius {radius} exceeds the cell size {self.cell}")
        centres = np.asarray(centres, np.float64)
        base = np.floor(centres / self.cell).astype(np.int64)
        cells = base[:, None, :] + _OFFSETS[None, :, :]  # [Q, 9, 2]
        keys = _keys(cells).ravel()
        lo = np.searchsorted(self.sorted_keys, keys, side="left")
        hi = np.searchsorted(self.sorted_keys, keys, side="right")
        counts = hi - lo
        total = int(counts.sum())
        if total == 0:
            empty = np.zeros(0, np.int64)
            return empty, empty, np.zeros(0)
        query = np.repeat(np.repeat(np.arange(centres.shape[0]), 9), counts)
        within = np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts)
        point = self.order[np.repeat(lo, counts) + within]
        delta = self.points[point] - centres[query]
        distance = np.sqrt((delta * delta).sum(axis=1))
        keep = distance <= radius
        return query[keep], point[keep], distance[keep]


# Below this many points one dense distance matrix is cheaper than hashing.
DENSE_LIMIT = 96


def close_pairs(points: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every unordered pair (i < j) of ``points`` closer than ``radius``, with its distance."""
    if points.shape[0] <= DENSE_LIMIT:
        delta = points[:, None, :] - points[None, :, :]
        d2 = (delta * delta).sum(axis=-1)
        i, j = np.nonzero(np.triu(d2 <= radius * radius, k=1))
        return i, j, np.sqrt(d2[i, j])
    index = GridIndex(points, radius)
    i, j, d = index.query(points, radius)
    keep = i < j
    return i[keep], j[keep], d[keep]
