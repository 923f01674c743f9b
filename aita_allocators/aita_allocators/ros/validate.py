"""Checks every node applies to what it receives: a forged or malformed message is dropped
and counted, never allowed to crash a node or corrupt a belief.

Each check returns None when the message is acceptable, else the reason it is not.
"""
from __future__ import annotations

import math
from collections import Counter
from typing import Any

import numba as nb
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
    if roster and int(np.max(msg.area)) > 3:
        return "area code out of range"
    return None


def rows_problem(rows: StatusTable, roster: int, step: int) -> str | None:
    """Rows as broadcasts of ``step``: robots of the roster, each once; task and state in
    range; finite poses; gossip naming robots of the roster, each once per row, with tasks
    and states in range, heard no later than ``step``. None when acceptable."""
    code = _check_rows(rows.robot_id, rows.task, rows.state, rows.pose, rows.known_count, rows.known_ids,
                       rows.known_tasks, rows.known_states, rows.known_heard_step, roster, step, N_TASKS, N_STATES)
    return _ROW_PROBLEMS[code]


_ROW_PROBLEMS = (None, "robot_id not in the roster, or twice", "task or state out of range", "pose not finite",
                 "gossip names robots outside the roster", "gossip names a robot twice",
                 "gossip task or state out of range", "gossip heard in the future")


@nb.njit(cache=True)
def _check_rows(robot_id: np.ndarray, task: np.ndarray, state: np.ndarray, pose: np.ndarray, count: np.ndarray,
                ids: np.ndarray, tasks: np.ndarray, states: np.ndarray, heard: np.ndarray, roster: int, step: int,
                n_tasks: int, n_states: int) -> int:
    """The first problem of the rows, as an index into ``_ROW_PROBLEMS`` (0: none), in one
    compiled pass (every process checks every statuses message it reads, every step)."""
    seen = np.zeros(roster, np.bool_)
    for r in range(robot_id.shape[0]):
        if robot_id[r] < 0 or robot_id[r] >= roster or seen[robot_id[r]]:
            return 1
        seen[robot_id[r]] = True
    for r in range(robot_id.shape[0]):
        if task[r] < NO_TASK or task[r] >= n_tasks or state[r] < 0 or state[r] >= n_states:
            return 2
        for k in range(pose.shape[1]):
            if not np.isfinite(pose[r, k]):
                return 3
    entry = 0
    for r in range(robot_id.shape[0]):
        seen[:] = False
        for _ in range(count[r]):
            j = ids[entry]
            if j < 0 or j >= roster:
                return 4
            if seen[j]:
                return 5
            seen[j] = True
            entry += 1
    for e in range(ids.shape[0]):
        if tasks[e] < NO_TASK or tasks[e] >= n_tasks or states[e] < 0 or states[e] >= n_states:
            return 6
        if heard[e] > step:
            return 7
    return 0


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
