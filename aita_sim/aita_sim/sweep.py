"""Experiment grids: the ``sweep:`` section of a config expanded into runs.

``sweep: {seeds: [...], groups: [{allocators: [...], robots: [...], <dotted.key>: [values]}]}``
gives, per group, every combination of allocator, robot count, each listed key's values and
seed. Every point is validated as a full experiment before anything runs.
"""
from __future__ import annotations

import copy
import itertools
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from aita_allocators.core.typed_config import ConfigError
from aita_sim.config import Experiment, experiment_from_mapping


@dataclass(frozen=True)
class SweepPoint:
    """One run of a grid."""

    name: str
    allocator: str
    robots: int
    seed: int
    settings: tuple[tuple[str, Any], ...]  # (dotted key, value) beyond allocator, robots, seed

    def label(self) -> str:
        """The configuration without the seed (runs that differ only by seed share it)."""
        extra = ",".join(f"{k}={v}" for k, v in self.settings)
        return f"{self.allocator} x{self.robots}" + (f" {extra}" if extra else "")


def _set(data: dict[str, Any], key: str, value: Any, where: str) -> None:
    node = data
    parts = key.split(".")
    for part in parts[:-1]:
        if not isinstance(node.get(part), dict):
            raise ConfigError(where, f"unknown key {key!r}")
        node = node[part]
    if parts[-1] not in node:
        raise ConfigError(where, f"unknown key {key!r}")
    node[parts[-1]] = copy.deepcopy(value)


def _slug(value: Any) -> str:
    """A folder-safe rendering of a key or value."""
    if isinstance(value, (list, tuple)):
        return "_".join(_slug(v) for v in value)
    return re.sub(r"[^A-Za-z0-9.]+", "_", str(value)).strip("_")


def point_config(base: Mapping[str, Any], point: SweepPoint) -> dict[str, Any]:
    """The full config mapping of one point (without the sweep section)."""
    data = copy.deepcopy(dict(base))
    data.pop("sweep", None)
    data["run"]["allocator"], data["run"]["robots"], data["run"]["seed"] = point.allocator, point.robots, point.seed
    for key, value in point.settings:
        _set(data, key, value, f"sweep.{key}")
    return data


def expand(base: Mapping[str, Any]) -> list[SweepPoint]:
    """Every point of the grid (raises :class:`ConfigError` naming the key of a bad grid)."""
    sweep = base.get("sweep")
    if not isinstance(sweep, Mapping):
        raise ConfigError("sweep", "this config has no sweep section")
    unknown = sorted(set(sweep) - {"seeds", "groups"})
    if unknown:
        raise ConfigError(f"sweep.{unknown[0]}", "unknown key (known: groups, seeds)")
    seeds = sweep.get("seeds")
    if not isinstance(seeds, list) or not seeds or not all(isinstance(s, int) and s >= 0 for s in seeds):
        raise ConfigError("sweep.seeds", "must be a list of seeds >= 0")
    groups = sweep.get("groups")
    if not isinstance(groups, list) or not groups:
        raise ConfigError("sweep.groups", "must be a list of groups")
    points: dict[str, SweepPoint] = {}
    for g, group in enumerate(groups):
        where = f"sweep.groups[{g}]"
        if not isinstance(group, Mapping):
            raise ConfigError(where, "must be a mapping")
        allocators = group.get("allocators", [base["run"]["allocator"]])
        robots = group.get("robots", [base["run"]["robots"]])
        axes = {k: v for k, v in group.items() if k not in ("allocators", "robots")}
        for key, values in [("allocators", allocators), ("robots", robots), *axes.items()]:
            if not isinstance(values, list) or not values:
                raise ConfigError(f"{where}.{key}", "must be a non-empty list of values")
        keys = sorted(axes)
        for allocator, n, *values in itertools.product(allocators, robots, *(axes[k] for k in keys)):
            settings = tuple(zip(keys, values))
            for seed in seeds:
                extra = "".join(f"-{_slug(k.split('.')[-1])}{_slug(v)}" for k, v in settings)
                name = f"{allocator}-r{n}{extra}-s{seed}"
                point = SweepPoint(name=name, allocator=str(allocator), robots=int(n), seed=int(seed),
                                   settings=settings)
                points.setdefault(name, point)
    return list(points.values())


def validate(base: Mapping[str, Any], points: list[SweepPoint]) -> list[Experiment]:
    """Every point as a validated experiment."""
    out = []
    for point in points:
        try:
            out.append(experiment_from_mapping(point_config(base, point)))
        except ConfigError as error:
            raise ConfigError(error.key, f"{str(error).split(': ', 1)[1]} (in sweep point {point.name})") from None
    return out
