"""The control protocol between the launcher and the world node, one typed format/parse pair.

The world writes one line per event on its stdout (``world: `` and a JSON object with the
event's kind and fields); the launcher acknowledges the nest's transitions with one line on
the world's stdin. Lines that are not events (a library printing to stdout) parse as None.
"""
from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from typing import Any, ClassVar

PREFIX = "world: "


@dataclass(frozen=True)
class GraphComplete:
    """Every node of the run is matched; stepping starts."""

    kind: ClassVar[str] = "graph_complete"
    robot_count: int


@dataclass(frozen=True)
class Progress:
    """A step was reached (every 100 steps)."""

    kind: ClassVar[str] = "progress"
    step: int
    processed: int


@dataclass(frozen=True)
class RobotsFailed:
    """The fault schedule broke these robots down: the launcher kills their processes."""

    kind: ClassVar[str] = "robots_failed"
    step: int
    robots: tuple[int, ...]


@dataclass(frozen=True)
class RobotsUnresponsive:
    """These robots did not answer within ``ros.step_timeout_s``; the run goes on without them."""

    kind: ClassVar[str] = "robots_unresponsive"
    step: int
    robots: tuple[int, ...]


@dataclass(frozen=True)
class NestTransition:
    """A scheduled nest outage begins (``down``: kill the nest) or ends (``up``: respawn it);
    the world holds the step until the launcher acknowledges."""

    kind: ClassVar[str] = "nest"
    event: str  # "down" | "up"
    step: int


@dataclass(frozen=True)
class Finished:
    """The end condition was reached; the world exits after its last messages are acked."""

    kind: ClassVar[str] = "finished"
    step: int
    processed: int
    rejected: int
    wall_s: float


Event = GraphComplete | Progress | RobotsFailed | RobotsUnresponsive | NestTransition | Finished
_KINDS: dict[str, type[Any]] = {cls.kind: cls for cls in
                                (GraphComplete, Progress, RobotsFailed, RobotsUnresponsive, NestTransition, Finished)}

# The launcher's acknowledgements on the world's stdin.
NEST_KILLED = "nest killed"
NEST_RESPAWNED = "nest respawned"


def format_event(event: Event) -> str:
    """The stdout line of an event."""
    return PREFIX + json.dumps({"kind": event.kind, **dataclasses.asdict(event)})


def parse_event(line: str) -> Event | None:
    """The event a stdout line carries, or None for any other line."""
    if not line.startswith(PREFIX):
        return None
    try:
        data = json.loads(line[len(PREFIX):])
        cls = _KINDS[data.pop("kind")]
        fields = {f.name: f.type for f in dataclasses.fields(cls)}
        if set(data) != set(fields):
            return None
        if "robots" in data:
            data["robots"] = tuple(int(r) for r in data["robots"])
        event: Event = cls(**data)
        return event
    except (ValueError, KeyError, TypeError, AttributeError):
        return None
