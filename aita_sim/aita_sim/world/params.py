"""Typed settings of the world, built from the config's ``robot``, ``arena``, ``workforce``
and ``faults`` sections (every default lives in configs/default.yaml)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import TASK_NAMES
from aita_sim.world.arena import ArenaParams


@dataclass(frozen=True)
class RobotParams:
    """A Thymio II: size, drive, sensors, and how it steers."""

    radius: float
    wheel_base: float
    max_speed: float
    sensor_range: float
    pickup_radius: float
    avoidance: bool
    # Steering: turn rate per radian of heading error (1/s).
    turn_gain: float
    # Weight of the proximity-sensor repulsion against the pull of the goal.
    avoid_gain: float
    # A waypoint not reached within this many steps is replaced.
    waypoint_timeout: int
    # A waypoint closer than this is reached (metres).
    waypoint_reached: float
    # Rounds of pushing overlapping robots apart per step (more: stiffer crowds, slower steps).
    contact_passes: int
    # A forager that picked up a raw resource within this many steps searches near that point
    # (within forage_memory_radius) rather than anywhere: the thesis' idea of a robot's short
    # memory of its last foraging point. 0: no memory.
    forage_memory_steps: int
    forage_memory_radius: float
    # Where robots start: anywhere in the foraging area, or at home (the dump area; the thesis).
    start: Literal["forage", "home"]
    # How a forager searches: drive straight to random waypoints, or a random walk at
    # random_walk_speed turning up to random_walk_turn radians a step (the thesis' random wheel
    # speeds, about 0.01 m per step).
    search: Literal["waypoints", "random_walk"]
    random_walk_speed: float
    random_walk_turn: float
    # After dropping a raw resource, a forager drives back to where it picked it up before it
    # searches again (the thesis).
    return_to_pickup: bool
    # Where a carrier drops: at a random point of the area it reaches, or anywhere in the area on
    # its way to the area's marker point (its centre; the thesis' robots steer to fixed markers).
    drop_point: Literal["random", "marker"]

    def validate(self, prefix: str) -> None:
        for name in ("radius", "wheel_base", "max_speed", "sensor_range", "pickup_radius", "waypoint_reached"):
            require(getattr(self, name) > 0, sub(prefix, name), "must be > 0")
        require(self.waypoint_timeout >= 1, sub(prefix, "waypoint_timeout"), "must be >= 1 step")
        require(self.contact_passes >= 1, sub(prefix, "contact_passes"), "must be >= 1")
        require(self.forage_memory_steps >= 0, sub(prefix, "forage_memory_steps"), "must be >= 0 (0: off)")
        require(self.forage_memory_radius > 0, sub(prefix, "forage_memory_radius"), "must be > 0")
        require(0 < self.random_walk_speed <= self.max_speed, sub(prefix, "random_walk_speed"),
                "must be > 0 and at most max_speed")
        require(0 <= self.random_walk_turn <= 3.1416, sub(prefix, "random_walk_turn"), "must be in [0, pi] radians")


@dataclass(frozen=True)
class StageParams:
    """How long each stage of a resource's way waits, per task (foraging, nest processing,
    cleaning): the thesis' program holds and waits where the default model moves on at once."""

    # Steps a carrier waits at its drop point before the resource counts as dropped, each task a
    # range [low, high] drawn uniformly per drop ([0, 0]: at once).
    drop_wait: tuple[tuple[int, int], tuple[int, int], tuple[int, int]]
    # Steps a robot holds a resource where it picked it up before it carries it off.
    pick_hold: tuple[int, int, int]

    def validate(self, prefix: str) -> None:
        for task, (low, high) in zip(TASK_NAMES, self.drop_wait):
            require(0 <= low <= high, sub(prefix, "drop_wait"), f"{task}: need 0 <= low <= high, got [{low}, {high}]")
        require(all(h >= 0 for h in self.pick_hold), sub(prefix, "pick_hold"), "must be >= 0 steps")


@dataclass(frozen=True)
class WorkforceParams:
    """Robots leave at ``remove_at`` (after dropping what they carry) and come back at
    ``return_at``: those doing ``remove_task``, or else the first ``remove_count``."""

    remove_at: int | None
    return_at: int | None
    remove_task: str | None
    remove_count: int | None

    def validate(self, prefix: str) -> None:
        if self.remove_task is not None:
            require(self.remove_task in TASK_NAMES, sub(prefix, "remove_task"),
                    f"must be one of {', '.join(TASK_NAMES)}, got {self.remove_task!r}")
        if self.remove_at is not None:
            require(self.remove_task is not None or self.remove_count is not None, sub(prefix, "remove_task"),
                    "say which robots leave: remove_task or remove_count")
        if self.return_at is not None:
            require(self.remove_at is not None and self.return_at > self.remove_at, sub(prefix, "return_at"),
                    "must come after remove_at")


@dataclass(frozen=True)
class FaultParams:
    """Robots that fail (stop moving and answering) at a step, and the nest going down and
    coming back (its process killed and respawned in the ROS engine)."""

    fail_at: int | None
    fail_robots: tuple[int, ...]
    # Step the nest goes down: no report reaches it, robots keep their last assignment.
    nest_down_at: int | None
    # Step it is back, with an empty table (a restarted process remembers nothing); null: never.
    nest_up_at: int | None

    def validate(self, prefix: str) -> None:
        if self.nest_down_at is not None:
            require(self.nest_down_at >= 1, sub(prefix, "nest_down_at"), "must be >= 1 (after the start)")
        if self.nest_up_at is not None:
            require(self.nest_down_at is not None and self.nest_up_at > self.nest_down_at, sub(prefix, "nest_up_at"),
                    "must come after nest_down_at")

    def nest_reachable(self, step: int) -> bool:
        """Whether reports of this step can reach the nest."""
        if self.nest_down_at is None or step < self.nest_down_at:
            return True
        return self.nest_up_at is not None and step >= self.nest_up_at


@dataclass(frozen=True)
class WorldParams:
    """Everything the world needs."""

    arena: ArenaParams
    robot: RobotParams
    workforce: WorkforceParams
    faults: FaultParams
    stages: StageParams
    dt: float
