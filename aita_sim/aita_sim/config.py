"""The experiment config: one typed tree built from YAML, validated before anything starts.

:func:`experiment_from_mapping` validates a config mapping into an :class:`Experiment` (the
sections every node shares, :mod:`aita_allocators.run_config`, plus the world's and the
radio's); every error names its key. Reading files with ``extends:`` and ``--set`` is the
command line's job (``aita_tools.config_files``); :func:`load_experiment_file` reads a run
folder's resolved config.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from aita_allocators.core.aita import AitaParams
from aita_allocators.core.demand import DemandParams
from aita_allocators.core.typed_config import ConfigError, build, require
from aita_allocators.run_config import RecordParams, RosParams, RunParams, run_config_from_mapping, section
from aita_sim.radio import RadioParams
from aita_sim.world.arena import ArenaParams
from aita_sim.world.params import FaultParams, RobotParams, StageParams, WorkforceParams, WorldParams


@dataclass(frozen=True)
class Experiment:
    """A whole, validated experiment config."""

    run: RunParams
    demand: DemandParams
    world: WorldParams
    radio: RadioParams
    record: RecordParams
    ros: RosParams
    aita: AitaParams
    allocator_params: object
    raw: Mapping[str, Any]


_SECTIONS = ("run", "demand", "arena", "robot", "stages", "radio", "workforce", "faults", "record", "ros", "aita",
             "allocators", "sweep")


def experiment_from_mapping(data: Mapping[str, Any]) -> Experiment:
    """Validate a config mapping into an :class:`Experiment` (raises :class:`ConfigError`)."""
    unknown = sorted(set(data) - set(_SECTIONS))
    if unknown:
        raise ConfigError(unknown[0], f"unknown section (known: {', '.join(_SECTIONS)})")
    for name in _SECTIONS[:-1]:
        section(data, name)
    shared = run_config_from_mapping(data)
    run = shared.run
    world = WorldParams(arena=build(ArenaParams, data["arena"], "arena"),
                        robot=build(RobotParams, data["robot"], "robot"),
                        workforce=build(WorkforceParams, data["workforce"], "workforce"),
                        faults=build(FaultParams, data["faults"], "faults"),
                        stages=build(StageParams, section(data, "stages"), "stages"), dt=run.dt)
    for robot in world.faults.fail_robots:
        require(0 <= robot < run.robots, "faults.fail_robots", f"robot {robot} is not in the roster of {run.robots}")
    return Experiment(run=run, demand=shared.demand, world=world,
                      radio=build(RadioParams, data["radio"], "radio"),
                      record=shared.record, ros=shared.ros, aita=shared.aita,
                      allocator_params=shared.allocator_params, raw=data)


def load_experiment_file(path: str | Path) -> Experiment:
    """The validated experiment of a run folder's resolved config file."""
    return experiment_from_mapping(yaml.safe_load(Path(path).read_text()))
