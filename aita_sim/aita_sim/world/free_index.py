"""Where the free resources lie: a cell list kept from step to step.

A resource is free while nobody carries it and it is not fully processed; only free
resources can be picked. The list changes only when one is picked (it leaves) or dropped (it
comes back at its drop point, one stage on), so the world's step updates it in place instead
of binning every resource again each step (at 2,000 resources the rebuild was over a third
of the world's step). Within a cell the order is arbitrary: a pick takes the nearest resource,
the lowest index on a tie, whatever order the candidates come in.
"""
from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from aita_sim.world.cells import cell_of, grid_of

NOT_LISTED = -1


@dataclass
class FreeIndex:
    """Doubly linked chains of free resources per grid cell."""

    head: np.ndarray  # int64 [cells]: first resource of each cell's chain, or -1
    nxt: np.ndarray  # int64 [M]: next resource in its chain, or -1
    prev: np.ndarray  # int64 [M]: previous resource in its chain, or -1
    cell: np.ndarray  # int64 [M]: the cell a resource is listed in, or NOT_LISTED
    grid: np.ndarray  # float64 [5]: cell width, cells across, cells down, the arena's half width and height

    @classmethod
    def build(cls, res_pos: np.ndarray, res_stage: np.ndarray, res_carrier: np.ndarray, processed: int,
              reach: float, half_w: float, half_h: float) -> FreeIndex:
        """Every free resource listed, on :func:`~aita_sim.world.cells.grid_of`'s grid for
        all resources with cells at least ``reach`` wide."""
        m = res_pos.shape[0]
        width, nx, ny = grid_of(reach, half_w, half_h, m)
        index = cls(head=np.full(nx * ny, -1, np.int64), nxt=np.full(m, -1, np.int64), prev=np.full(m, -1, np.int64),
                    cell=np.full(m, NOT_LISTED, np.int64), grid=np.array([width, nx, ny, half_w, half_h]))
        index.refill(res_pos, res_stage, res_carrier, processed)
        return index

    def refill(self, res_pos: np.ndarray, res_stage: np.ndarray, res_carrier: np.ndarray, processed: int) -> None:
        """List again exactly the free resources, where they are now (after resources were
        moved by hand, as tests do)."""
        _refill(res_pos, res_stage, res_carrier, processed, self.head, self.nxt, self.prev, self.cell, self.grid)


@nb.njit(cache=True, inline="always")
def cell_at(x: float, y: float, grid: np.ndarray) -> tuple[int, int]:
    """The grid cell (column, row) of a point, clamped to the grid."""
    return cell_of(x, y, grid[3], grid[4], grid[0], int(grid[1]), int(grid[2]))


@nb.njit(cache=True)
def insert(r: int, x: float, y: float, head: np.ndarray, nxt: np.ndarray, prev: np.ndarray, cell: np.ndarray,
           grid: np.ndarray) -> None:
    """List resource ``r`` at (x, y)."""
    cx, cy = cell_at(x, y, grid)
    c = cx * int(grid[2]) + cy
    first = head[c]
    prev[r], nxt[r] = -1, first
    if first >= 0:
        prev[first] = r
    head[c], cell[r] = r, c


@nb.njit(cache=True)
def remove(r: int, head: np.ndarray, nxt: np.ndarray, prev: np.ndarray, cell: np.ndarray) -> None:
    """Take resource ``r`` off its chain (nothing if it is not listed)."""
    c = cell[r]
    if c == NOT_LISTED:
        return
    before, after = prev[r], nxt[r]
    if before >= 0:
        nxt[before] = after
    else:
        head[c] = after
    if after >= 0:
        prev[after] = before
    prev[r], nxt[r], cell[r] = -1, -1, NOT_LISTED


@nb.njit(cache=True)
def _refill(res_pos: np.ndarray, res_stage: np.ndarray, res_carrier: np.ndarray, processed: int, head: np.ndarray,
            nxt: np.ndarray, prev: np.ndarray, cell: np.ndarray, grid: np.ndarray) -> None:
    head[:] = -1
    nxt[:] = -1
    prev[:] = -1
    cell[:] = NOT_LISTED
    for r in range(res_pos.shape[0] - 1, -1, -1):
        if res_carrier[r] < 0 and res_stage[r] < processed:
            insert(r, res_pos[r, 0], res_pos[r, 1], head, nxt, prev, cell, grid)
