"""The arena's geometry for the compiled loops: the box (half extents and the nest areas'
rectangles) as one bundle, which area a point is in, a point drawn inside an area, and
keeping discs inside the box."""
from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from aita_sim.world.arena import FORAGE


class Box(NamedTuple):
    """The arena as the compiled loops see it (a plain tuple, so numba takes it as is)."""

    half_w: float
    half_h: float
    areas: np.ndarray  # float64 [4, 4]: per area code, (x0, y0, x1, y1); row FORAGE unused


@nb.njit(cache=True, inline="always")
def area_at(x: float, y: float, areas: np.ndarray) -> int:
    """Area code of one point (FORAGE outside the nest areas)."""
    code = FORAGE
    for c in range(1, 4):
        if areas[c, 0] <= x <= areas[c, 2] and areas[c, 1] <= y <= areas[c, 3]:
            code = c
    return code


@nb.njit(cache=True, inline="always")
def well_inside(code: int, x: float, y: float, margin: float, areas: np.ndarray) -> bool:
    """Whether a point lies in nest area ``code`` at least ``margin`` from its edges."""
    return (areas[code, 0] + margin <= x <= areas[code, 2] - margin
            and areas[code, 1] + margin <= y <= areas[code, 3] - margin)


@nb.njit(cache=True, inline="always")
def point_in(code: int, u0: float, u1: float, margin: float, box: Box) -> tuple[float, float]:
    """A point inside an area (FORAGE: anywhere in the box) from two uniforms."""
    if code == FORAGE:
        lo_x, lo_y = -box.half_w + margin, -box.half_h + margin
        hi_x, hi_y = box.half_w - margin, box.half_h - margin
    else:
        lo_x, lo_y = box.areas[code, 0] + margin, box.areas[code, 1] + margin
        hi_x, hi_y = box.areas[code, 2] - margin, box.areas[code, 3] - margin
    return lo_x + u0 * (hi_x - lo_x), lo_y + u1 * (hi_y - lo_y)


@nb.njit(cache=True)
def areas_of(pos: np.ndarray, areas: np.ndarray) -> np.ndarray:
    """Area code of each point [N, 2]."""
    out = np.empty(pos.shape[0], np.uint8)
    for i in range(pos.shape[0]):
        out[i] = area_at(pos[i, 0], pos[i, 1], areas)
    return out


@nb.njit(cache=True)
def clamp(pos: np.ndarray, radius: float, box: Box) -> None:
    """Keep every disc inside the box."""
    for i in range(pos.shape[0]):
        pos[i, 0] = min(max(pos[i, 0], -box.half_w + radius), box.half_w - radius)
        pos[i, 1] = min(max(pos[i, 1], -box.half_h + radius), box.half_h - radius)
