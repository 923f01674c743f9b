"""The sections of an experiment config that every node of a run reads: ``run``, ``record``,
``ros``, ``demand``, ``aita`` and the chosen allocator's section. The world's and the radio's
sections are added on top by :mod:`aita_sim.config`; a robot node needs only these, so the
allocator package reads them without depending on the world.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from aita_allocators.algorithms import available, make_params
from aita_allocators.core.aita import AitaParams
from aita_allocators.core.demand import DemandParams
from aita_allocators.core.typed_config import ConfigError, build, require, sub
from aita_allocators.placement import Hosts


@dataclass(frozen=True)
class RunParams:
    """What to run and when to stop."""

    allocator: str
    robots: int
    seed: int
    # Hard stop (steps); the run also stops when target_processed resources are processed.
    max_steps: int
    target_processed: int | None
    # Seconds of simulated time per step.
    dt: float
    # Steps of silence after which a robot no longer counts as supply.
    gone_after: int

    def validate(self, prefix: str) -> None:
        names = sorted(available())
        require(self.allocator in names, sub(prefix, "allocator"),
                f"unknown allocator {self.allocator!r} (known: {', '.join(names)})")
        require(self.robots >= 1, sub(prefix, "robots"), f"must be >= 1, got {self.robots}")
        require(self.seed >= 0, sub(prefix, "seed"), "must be >= 0")
        require(self.max_steps >= 1, sub(prefix, "max_steps"), "must be >= 1")
        require(self.target_processed is None or self.target_processed >= 1, sub(prefix, "target_processed"),
                "must be >= 1 or null")
        require(self.dt > 0, sub(prefix, "dt"), "must be > 0 seconds")
        require(self.gone_after >= 1, sub(prefix, "gone_after"), "must be >= 1 step")


@dataclass(frozen=True)
class RecordParams:
    """What the run's bag holds: demand/supply, radio counts and clock every step; robot
    statuses and world snapshots every few steps (and always at the last step)."""

    status_every: int
    snapshot_every: int
    batch_steps: int
    writer: str  # in-process engine: "process" (a writer process of its own) or "inline"

    def validate(self, prefix: str) -> None:
        require(self.status_every >= 1, sub(prefix, "status_every"), "must be >= 1 step")
        require(self.snapshot_every >= 1, sub(prefix, "snapshot_every"), "must be >= 1 step")
        require(self.batch_steps >= 1, sub(prefix, "batch_steps"), "must be >= 1 step")
        require(self.writer in ("process", "inline"), sub(prefix, "writer"), "must be process or inline")


@dataclass(frozen=True)
class RosParams:
    """How the ROS engine lays out its processes."""

    # Robot processes per host, its robots spread evenly over them (each runs an EventsExecutor).
    robot_processes_per_host: int
    # Robots a robot process hosts at least (a host with fewer runs them in one process).
    min_robots_per_process: int
    # Seconds the world waits for a robot's assignment before marking it unresponsive.
    step_timeout_s: float
    # Seconds of silence after which the world sends a step's sensing again.
    resend_s: float
    # Seconds to wait for the whole node graph to come up.
    startup_timeout_s: float
    # Steps between two frames for the viewers' topics.
    viewer_every: int
    # Seconds between two samples of every node process's resident memory (logs/memory.csv).
    memory_sample_s: float
    # Steps of input a robot node buffers ahead of the step it works on; older input is dropped
    # (a robot that has fallen this far behind, or stopped, must not grow without bound).
    pending_steps: int
    # Seconds a robot waits for the nest's reply before treating the report as lost.
    report_timeout_s: float
    # Restart the nest process if it dies outside a scheduled outage.
    respawn_nest: bool
    # Steps per topic the recorder remembers to drop duplicate messages.
    duplicate_window: int
    # Robot processes on other hosts (null: every process on this host).
    hosts: Hosts | None

    def validate(self, prefix: str) -> None:
        require(self.robot_processes_per_host >= 1, sub(prefix, "robot_processes_per_host"), "must be >= 1")
        require(self.min_robots_per_process >= 1, sub(prefix, "min_robots_per_process"), "must be >= 1")
        require(self.step_timeout_s > 0, sub(prefix, "step_timeout_s"), "must be > 0")
        require(0 < self.resend_s, sub(prefix, "resend_s"), "must be > 0")
        require(self.startup_timeout_s > 0, sub(prefix, "startup_timeout_s"), "must be > 0")
        require(self.viewer_every >= 1, sub(prefix, "viewer_every"), "must be >= 1 step")
        require(self.memory_sample_s > 0, sub(prefix, "memory_sample_s"), "must be > 0")
        require(self.pending_steps >= 2, sub(prefix, "pending_steps"), "must be >= 2 steps")
        require(self.duplicate_window >= 1, sub(prefix, "duplicate_window"), "must be >= 1 step")
        require(0 < self.report_timeout_s < self.step_timeout_s, sub(prefix, "report_timeout_s"),
                "must be > 0 and shorter than ros.step_timeout_s (or a robot waiting for a dead nest "
                "is taken for dead itself)")


@dataclass(frozen=True)
class RunConfig:
    """The validated sections every node of a run shares."""

    run: RunParams
    demand: DemandParams
    record: RecordParams
    ros: RosParams
    aita: AitaParams
    allocator_params: object


def section(data: Mapping[str, Any], name: str) -> Any:
    """Section ``name`` of a config mapping (raises :class:`ConfigError` when it is missing)."""
    if name not in data:
        raise ConfigError(name, "missing section")
    return data[name]


def run_config_from_mapping(data: Mapping[str, Any]) -> RunConfig:
    """Validate the shared sections of a config mapping (raises :class:`ConfigError`)."""
    run = build(RunParams, section(data, "run"), "run")
    allocators = section(data, "allocators")
    if not isinstance(allocators, Mapping) or run.allocator not in allocators:
        raise ConfigError(f"allocators.{run.allocator}", "missing section for the chosen allocator")
    own = allocators[run.allocator]
    if isinstance(own, Mapping) and own.get("gone_after") is not None:
        # An allocator's own forgetting time (the thesis' DAITA forgets a robot after 150 steps,
        # its nest after 2000) replaces run.gone_after for its runs.
        key = f"allocators.{run.allocator}.gone_after"
        gone = own["gone_after"]
        require(isinstance(gone, int) and not isinstance(gone, bool) and gone >= 1, key, "must be an integer >= 1")
        run = dataclasses.replace(run, gone_after=gone)
    aita = section(data, "aita")
    ros = build(RosParams, section(data, "ros"), "ros")
    if ros.hosts is not None:
        ros.hosts.check_robots(run.robots, "ros.hosts")
    return RunConfig(run=run, demand=build(DemandParams, section(data, "demand"), "demand"),
                     record=build(RecordParams, section(data, "record"), "record"),
                     ros=ros,
                     aita=build(AitaParams, aita, "aita"),
                     allocator_params=make_params(run.allocator, allocators[run.allocator], aita))
