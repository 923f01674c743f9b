"""The arena: a closed box with three nest areas (dump, transit, waste); the rest is forage."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aita_allocators.core.typed_config import require, sub

# Area codes, as in aita_msgs/WorldSensing.
FORAGE, DUMP, TRANSIT, WASTE = 0, 1, 2, 3
AREA_NAMES = ("forage", "dump", "transit", "waste")


@dataclass(frozen=True)
class ArenaParams:
    """Sizes in metres; nest areas given by their lower-left corners."""

    width: float
    height: float
    area_size: float
    dump: tuple[float, float]
    transit: tuple[float, float]
    waste: tuple[float, float]
    resources: int
    # Every length above is multiplied by this (benchmarks grow the arena with the swarm).
    scale: float

    def validate(self, prefix: str) -> None:
        require(self.width > 0 and self.height > 0, sub(prefix, "width"), "the arena must have a positive size")
        require(self.area_size > 0, sub(prefix, "area_size"), "must be > 0")
        require(self.resources >= 0, sub(prefix, "resources"), "must be >= 0")
        require(self.scale > 0, sub(prefix, "scale"), "must be > 0")
        for name in ("dump", "transit", "waste"):
            x, y = getattr(self, name)
            inside = (-self.width / 2 <= x and x + self.area_size <= self.width / 2
                      and -self.height / 2 <= y and y + self.area_size <= self.height / 2)
            require(inside, sub(prefix, name), "the area must lie inside the arena")


@dataclass(frozen=True)
class Arena:
    """The arena's geometry after scaling; areas are rows [x0, y0, x1, y1] in code order."""

    half_width: float
    half_height: float
    areas: np.ndarray  # [4, 4]; row 0 (forage) unused

    @classmethod
    def from_params(cls, p: ArenaParams) -> Arena:
        """Scale the configured geometry."""
        s = p.scale
        areas = np.zeros((4, 4))
        for code, corner in ((DUMP, p.dump), (TRANSIT, p.transit), (WASTE, p.waste)):
            x, y = corner[0] * s, corner[1] * s
            areas[code] = (x, y, x + p.area_size * s, y + p.area_size * s)
        return cls(half_width=p.width * s / 2, half_height=p.height * s / 2, areas=areas)

    def area_of(self, pos: np.ndarray) -> np.ndarray:
        """Area code of each point [N, 2] (FORAGE outside the nest areas)."""
        out = np.full(pos.shape[0], FORAGE, np.uint8)
        for code in (DUMP, TRANSIT, WASTE):
            x0, y0, x1, y1 = self.areas[code]
            inside = (pos[:, 0] >= x0) & (pos[:, 0] <= x1) & (pos[:, 1] >= y0) & (pos[:, 1] <= y1)
            out[inside] = code
        return out

    def centre(self, code: int) -> np.ndarray:
        """Centre point of a nest area."""
        x0, y0, x1, y1 = self.areas[code]
        return np.array([(x0 + x1) / 2, (y0 + y1) / 2])

    def point_in(self, codes: np.ndarray, u: np.ndarray, margin: float) -> np.ndarray:
        """Points inside each given area (FORAGE: anywhere in the box), from uniforms u [N, 2]."""
        lo = np.empty((codes.shape[0], 2))
        hi = np.empty((codes.shape[0], 2))
        lo[:] = (-self.half_width + margin, -self.half_height + margin)
        hi[:] = (self.half_width - margin, self.half_height - margin)
        for code in (DUMP, TRANSIT, WASTE):
            mask = codes == code
            x0, y0, x1, y1 = self.areas[code]
            lo[mask] = (x0 + margin, y0 + margin)
            hi[mask] = (x1 - margin, y1 - margin)
        return lo + u * (hi - lo)
