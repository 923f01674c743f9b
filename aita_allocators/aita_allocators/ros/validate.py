"""Checks every node applies to what it receives: a forged or malformed message is dropped
and counted, never allowed to crash a node or corrupt a belief.

Each check returns None when the message is acceptable, else the reason it is not.
"""
from __future__ import annotations

import math
from collections import Counter
from typing import Any

import numpy as np

from aita_allocators.core.vocabulary import N_STATES, N_TASKS, NO_TASK
from aita_allocators.ros.status_rows import StatusTable


def _task_ok(task: int) -> bool:
    return NO_TASK <= int(task) < N_TASKS


def _state_ok(state: int) -> bool:
    return 0 <= int(state) < N_STATES


def report_problem(request: Any, roster: int, latest_step: int, potential_max: int = 3) -> str | None:
    """A CAITA report: the robot exists, the step does not go back in time, values in range
    (potentials up to what the run's potential rule produces)."""
    if not 0 <= request.robot_id < roster:
        return f"robot_id {request.robot_id} not in the roster"
    if request.step < latest_step:
        return f"step {request.step} before {latest_step}"
    if not _task_ok(request.task) or not _state_ok(request.state):
        return "task or state out of range"
    if any(int(p) > potential_max for p in request.potentials):
        return "potential out of range"
    return None


def sensing_problem(msg: Any, roster: int) -> str | None:
    """The world's sensing of a step: one row per robot of the roster, finite poses, areas
    and work of the right shape."""
    rows = (msg.live, msg.carrying, msg.area, msg.x, msg.y, msg.theta)
    if any(len(r) != roster for r in rows) or len(msg.work_done) != 3 * roster:
        return "arrays of the wrong length for the roster"
    if not all(np.isfinite(np.asarray(r, np.float64)).all() for r in (msg.x, msg.y, msg.theta)):
        return "pose not finite"
    if roster and max(msg.area) > 3:
        return "area code out of range"
    return None


def rows_problem(rows: StatusTable, roster: int, step: int) -> str | None:
    """Rows as broadcasts of ``step``: robots of the roster, each once; task and state in
    range; finite poses; gossip naming robots of the roster, each once per row, with tasks
    and states in range, heard no later than ``step``. None when acceptable."""
    if len(rows) and (rows.robot_id.max() >= roster or np.unique(rows.robot_id).shape[0] != len(rows)):
        return "robot_id not in the roster, or twice"
    if ((rows.task < NO_TASK) | (rows.task >= N_TASKS) | (rows.state < 0) | (rows.state >= N_STATES)).any():
        return "task or state out of range"
    if not np.isfinite(rows.pose).all():
        return "pose not finite"
    if rows.known_ids.shape[0]:
        if rows.known_ids.max() >= roster:
            return "gossip names robots outside the roster"
        pairs = rows.entry_row * roster + rows.known_ids
        if np.unique(pairs).shape[0] != pairs.shape[0]:
            return "gossip names a robot twice"
        if ((rows.known_tasks < NO_TASK) | (rows.known_tasks >= N_TASKS) | (rows.known_states < 0)
                | (rows.known_states >= N_STATES)).any():
            return "gossip task or state out of range"
        if rows.known_heard_step.max() > step:
            return "gossip heard in the future"
    return None


def delivery_problem(packet: np.ndarray, delivered: int, roster: int) -> str | None:
    """The radio's delivery: one entry per receiver pointing at one of the ``delivered``
    broadcasts, or -1 (the broadcasts a receiver reads are checked with :func:`rows_problem`)."""
    if packet.shape[0] != roster:
        return "packet array of the wrong length for the roster"
    if packet.shape[0] and (packet.min() < -1 or packet.max() >= delivered):
        return "packet index outside the delivered broadcasts"
    return None


_ROBOT_ARRAYS = ("robot_x", "robot_y", "robot_theta", "robot_task", "robot_state", "robot_carrying", "robot_active",
                 "robot_distance", "robot_activity_changes", "robot_task_changes")
_RESOURCE_ARRAYS = ("resource_x", "resource_y", "resource_stage")


def snapshot_problem(msg: Any, roster: int | None = None) -> str | None:
    """A WorldSnapshot (live, or read from a bag): one entry per robot (of the roster, when
    known) and per resource in every array, finite positions, codes in range."""
    # A bag of an older format lacks the newer arrays (bag format 3: one robot_switches).
    robots = {len(getattr(msg, name)) for name in _ROBOT_ARRAYS if hasattr(msg, name)}
    resources = {len(getattr(msg, name)) for name in _RESOURCE_ARRAYS}
    if len(robots) != 1 or len(resources) != 1:
        return "robot or resource arrays of different lengths"
    if roster is not None and robots != {roster}:
        return f"{robots.pop()} robots, the roster has {roster}"
    if not all(math.isfinite(float(v)) for name in ("robot_x", "robot_y", "resource_x", "resource_y")
               for v in getattr(msg, name)):
        return "position not finite"
    if any(not NO_TASK <= int(t) < N_TASKS for t in msg.robot_task) or any(int(v) > 3 for v in msg.resource_stage):
        return "task or stage out of range"
    return None


class Rejections:
    """Counts of dropped messages by topic and by reason (logged by the node, never raised):
    foreign (unsealed or replayed), malformed or stale messages."""

    def __init__(self, logger: Any) -> None:
        self.logger = logger
        self.counts: Counter[str] = Counter()
        self.by_topic: Counter[str] = Counter()

    def drop(self, topic: str, reason: str) -> None:
        """Count one message dropped on ``topic`` (or service); log the first of each kind."""
        key = f"{topic}: {reason.split(' ')[0]}"
        self.counts[key] += 1
        self.by_topic[topic] += 1
        if self.counts[key] == 1:
            self.logger.warn(f"dropped {topic}: {reason}")

    @property
    def total(self) -> int:
        """Messages dropped so far."""
        return sum(self.counts.values())
