"""Neighbour search for the compiled loops: a cell list over the closed, bounded arena, so
the cost per robot does not grow with the swarm (small crowds check every pair)."""
from __future__ import annotations

import numba as nb
import numpy as np

# Below this many robots checking every pair is cheaper than building a cell list.
DENSE_LIMIT = 64
# Cells per robot of a cell list (when its reach allows cells so small): at one per robot, a
# crowd in the nest (hundreds of robots where a 1,000-robot swarm comes home) packed a hundred
# robots into a cell and every query walked nine such; sixteen keep a cell to a few robots.
CELLS_PER_ROBOT = 16


@nb.njit(cache=True)
def grid_of(reach: float, half_w: float, half_h: float, count: int) -> tuple[float, int, int]:
    """A grid over the arena for ``count`` points: cell width (at least ``reach``, so a
    query looks at adjacent cells only, and no smaller than one point per cell on average, so a
    sparse crowd does not cost a huge, empty grid), cells across, cells down."""
    width = max(reach, np.sqrt(4 * half_w * half_h / max(count, 1)))
    return width, int(2 * half_w / width) + 1, int(2 * half_h / width) + 1


@nb.njit(cache=True, inline="always")
def cell_of(x: float, y: float, half_w: float, half_h: float, width: float, nx: int, ny: int) -> tuple[int, int]:
    """The cell (column, row) of a point, clamped to the grid."""
    return min(max(int((x + half_w) / width), 0), nx - 1), min(max(int((y + half_h) / width), 0), ny - 1)


@nb.njit(cache=True)
def cell_list(pos: np.ndarray, members: np.ndarray, cell: float, half_w: float, half_h: float
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int, int, float]:
    """Chains of ``members`` per grid cell: head[cell] -> first member row, nxt[row] -> next.
    The grid is :func:`grid_of`'s for cells at least ``cell`` wide, ``CELLS_PER_ROBOT`` per robot."""
    cell, nx, ny = grid_of(cell, half_w, half_h, members.shape[0] * CELLS_PER_ROBOT)
    head = np.full(nx * ny, -1, np.int64)
    nxt = np.full(members.shape[0], -1, np.int64)
    cells = np.empty(members.shape[0], np.int64)
    for row in range(members.shape[0] - 1, -1, -1):
        p = members[row]
        cx, cy = cell_of(pos[p, 0], pos[p, 1], half_w, half_h, cell, nx, ny)
        c = cx * ny + cy
        cells[row] = c
        nxt[row] = head[c]
        head[c] = row
    return head, nxt, cells, nx, ny, cell


@nb.njit(cache=True)
def close_pairs(pos: np.ndarray, members: np.ndarray, radius: float, half_w: float, half_h: float
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every unordered pair of ``members`` (robot ids) closer than ``radius``: (i, j, d),
    i and j robot ids, each pair once."""
    m = members.shape[0]
    if m <= DENSE_LIMIT:
        cap = m * (m - 1) // 2 + 1
        pi, pj, pd = np.empty(cap, np.int64), np.empty(cap, np.int64), np.empty(cap, np.float64)
        n = 0
        r2 = radius * radius
        for row in range(m):
            a = members[row]
            for other in range(row + 1, m):
                b = members[other]
                dx, dy = pos[a, 0] - pos[b, 0], pos[a, 1] - pos[b, 1]
                d2 = dx * dx + dy * dy
                if d2 <= r2:
                    pi[n], pj[n], pd[n] = a, b, np.sqrt(d2)
                    n += 1
        return pi[:n], pj[:n], pd[:n]
    head, nxt, cells, nx, ny, _ = cell_list(pos, members, radius, half_w, half_h)
    empty_i, empty_d = np.empty(0, np.int64), np.empty(0, np.float64)
    n = _cell_pairs(pos, members, radius, head, nxt, cells, nx, ny, empty_i, empty_i, empty_d, False)
    pi, pj, pd = np.empty(n, np.int64), np.empty(n, np.int64), np.empty(n, np.float64)
    _cell_pairs(pos, members, radius, head, nxt, cells, nx, ny, pi, pj, pd, True)
    return pi, pj, pd


@nb.njit(cache=True)
def _cell_pairs(pos: np.ndarray, members: np.ndarray, radius: float, head: np.ndarray, nxt: np.ndarray,
                cells: np.ndarray, nx: int, ny: int, pi: np.ndarray, pj: np.ndarray, pd: np.ndarray,
                fill: bool) -> int:
    """Count (and with ``fill``, write) the close pairs found through the cell list."""
    n = 0
    r2 = radius * radius
    for row in range(members.shape[0]):
        a = members[row]
        cx, cy = cells[row] // ny, cells[row] % ny
        for gx in range(max(cx - 1, 0), min(cx + 2, nx)):
            for gy in range(max(cy - 1, 0), min(cy + 2, ny)):
                other = head[gx * ny + gy]
                while other >= 0:
                    if other > row:
                        b = members[other]
                        dx, dy = pos[a, 0] - pos[b, 0], pos[a, 1] - pos[b, 1]
                        d2 = dx * dx + dy * dy
                        if d2 <= r2:
                            if fill:
                                pi[n], pj[n], pd[n] = a, b, np.sqrt(d2)
                            n += 1
                    other = nxt[other]
    return n
