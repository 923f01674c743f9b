"""Robot statuses as a table: many robots' statuses of a step in one ``StatusRows`` message.

A robot process sends its robots' rows of a step together (``RobotStatuses``), the radio
delivers the broadcasts it kept as rows (``RadioDelivery``), the recorder turns each row into
that robot's ``RobotStatus`` for the bag. Flat arrays cross the process boundary in a few
copies where one nested message per robot cost ~40 us each to build and as much to read.

:class:`StatusTable` is the rows as numpy arrays; :func:`table` builds rows from a batch's
decision and broadcasts, :class:`RowsWriter` / :class:`RowsReader` write and read a message
holding them straight as CDR bytes (:func:`table_of` reads rclpy's message),
:func:`packets_of` rebuilds the allocators' :class:`Packets`; the recorders make each
row the bag's ``RobotStatus`` (:mod:`aita_sim.recording.cdr`).
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numba as nb
import numpy as np

from aita_allocators.core.interface import Decision, OwnStatus, Packets
from aita_allocators.core.vocabulary import N_TASKS
from aita_allocators.ros.cdr_bytes import CdrReader, CdrWriter, MalformedCdr
from aita_msgs.msg import StatusRows

DATA_SLOTS = 4  # RobotStatus.allocator_data is float64[4]


class MalformedRows(ValueError):
    """A StatusRows message whose arrays do not form a table (forged or corrupt)."""


@dataclass
class StatusTable:
    """Rows of robot statuses (row ``i`` is robot ``robot_id[i]``) and their gossip entries
    (row ``i``'s are ``offsets[i]:offsets[i + 1]`` of the ``known_*`` arrays)."""

    robot_id: np.ndarray  # int64 [R]
    live: np.ndarray  # bool [R]
    task: np.ndarray  # int8 [R]
    state: np.ndarray  # int8 [R]
    go_home: np.ndarray  # bool [R]
    pose: np.ndarray  # float64 [R, 3]: x, y, theta
    carrying: np.ndarray  # bool [R]
    work_done: np.ndarray  # uint32 [R, 3]
    demand_belief: np.ndarray  # float64 [R, 3], NaN: no belief
    allocator_data: np.ndarray  # float64 [R, DATA_SLOTS]
    known_count: np.ndarray  # int64 [R]
    known_ids: np.ndarray  # int64 [K]
    known_tasks: np.ndarray  # int8 [K]
    known_states: np.ndarray  # int8 [K]
    known_work: np.ndarray  # uint32 [K, 3]
    known_heard_step: np.ndarray  # int64 [K]

    def __len__(self) -> int:
        return int(self.robot_id.shape[0])

    @property
    def offsets(self) -> np.ndarray:
        """Where each row's gossip entries start, and the end (int64 [R + 1])."""
        out = np.zeros(len(self) + 1, np.int64)
        np.cumsum(self.known_count, out=out[1:])
        return out

    @property
    def entry_row(self) -> np.ndarray:
        """The row each gossip entry belongs to (int64 [K])."""
        return np.repeat(np.arange(len(self)), self.known_count)


def table(robots: np.ndarray, live: np.ndarray, decision: Decision, packets: Packets | OwnStatus,
          pose: np.ndarray, carrying: np.ndarray, work: np.ndarray) -> StatusTable:
    """The rows of a batch: robot ``robots[i]``'s assignment is row ``i`` of ``decision``, its
    broadcast row ``i`` of ``packets`` (empty packets: the allocator broadcasts nothing)."""
    r = robots.shape[0]
    data = np.zeros((r, DATA_SLOTS))
    if isinstance(packets, OwnStatus):
        # One entry per row at most (its sender, once noted): what the whole-roster form gives.
        known = np.asarray(packets.heard, np.int64) >= 0
        count = known.astype(np.int64)
        ids, heard = np.asarray(packets.sender, np.int64)[known], np.asarray(packets.heard, np.int64)[known]
        tasks, states, known_work = packets.task[known], packets.state[known], packets.work[known]
        data[:, :packets.data.shape[1]] = packets.data
    elif len(packets):
        # One layout and type of each, so that the kernel compiled by :func:`warm_up` serves.
        count, ids, tasks, states, known_work, heard = _known_entries(
            np.ascontiguousarray(packets.heard, np.int64), np.ascontiguousarray(packets.task, np.int8),
            np.ascontiguousarray(packets.state, np.int8), np.ascontiguousarray(packets.work, np.uint32))
        data[:, :packets.data.shape[1]] = packets.data
    else:
        count = np.zeros(r, np.int64)
        ids, heard = np.zeros(0, np.int64), np.zeros(0, np.int64)
        tasks, states = np.zeros(0, np.int8), np.zeros(0, np.int8)
        known_work = np.zeros((0, N_TASKS), np.uint32)
    poses = np.zeros((r, 3))
    poses[:, :pose.shape[1]] = pose
    return StatusTable(robot_id=np.asarray(robots, np.int64), live=np.asarray(live, bool),
                       task=np.asarray(decision.task, np.int8), state=np.asarray(decision.state, np.int8),
                       go_home=np.asarray(decision.go_home, bool), pose=poses, carrying=np.asarray(carrying, bool),
                       work_done=np.asarray(work, np.uint32).reshape(r, N_TASKS),
                       demand_belief=np.asarray(decision.demand_belief, np.float64).reshape(r, N_TASKS),
                       allocator_data=data, known_count=count, known_ids=ids, known_tasks=np.asarray(tasks, np.int8),
                       known_states=np.asarray(states, np.int8),
                       known_work=np.asarray(known_work, np.uint32).reshape(-1, N_TASKS),
                       known_heard_step=np.asarray(heard, np.int64))


@nb.njit(cache=True)
def _known_entries(heard: np.ndarray, task: np.ndarray, state: np.ndarray,
                   work: np.ndarray) -> tuple[np.ndarray, ...]:
    """The gossip entries of packets (each row's robots heard of, ``heard >= 0``), row after
    row: per row their count, then each entry's robot, task, state, work and step heard.
    One pass where the masks and gathers cost ~20 numpy calls (~60 us at 40 robots)."""
    rows, roster = heard.shape
    count = np.zeros(rows, np.int64)
    for i in range(rows):
        for j in range(roster):
            if heard[i, j] >= 0:
                count[i] += 1
    k = int(count.sum())
    ids, heard_step = np.empty(k, np.int64), np.empty(k, np.int64)
    tasks, states = np.empty(k, np.int8), np.empty(k, np.int8)
    known_work = np.empty((k, work.shape[2]), np.uint32)
    at = 0
    for i in range(rows):
        for j in range(roster):
            if heard[i, j] >= 0:
                ids[at], heard_step[at] = j, heard[i, j]
                tasks[at], states[at] = task[i, j], state[i, j]
                known_work[at] = work[i, j]
                at += 1
    return count, ids, tasks, states, known_work, heard_step


def warm_up() -> None:
    """Compile (or load from numba's cache) what :func:`table` runs, before a lock step."""
    _known_entries(np.array([[-1, 2]], np.int64), np.zeros((1, 2), np.int8), np.zeros((1, 2), np.int8),
                   np.zeros((1, 2, N_TASKS), np.uint32))


def empty() -> StatusTable:
    """A table without rows."""
    return table_of(StatusRows())


def concat(tables: list[StatusTable]) -> StatusTable:
    """One table of several (rows in the given order)."""
    if not tables:
        return empty()
    if len(tables) == 1:
        return tables[0]
    return StatusTable(**{f.name: np.concatenate([getattr(t, f.name) for t in tables])
                          for f in fields(StatusTable)})


def take(rows: StatusTable, index: np.ndarray) -> StatusTable:
    """Rows ``index`` of a table, in that order, with their gossip entries."""
    index = np.asarray(index, np.int64)
    count = rows.known_count[index]
    starts = rows.offsets[index]
    # Entry positions: each chosen row's run of entries, back to back.
    within = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    entries = np.repeat(starts, count) + within
    per_row = {f.name: getattr(rows, f.name)[index] for f in fields(StatusTable)
               if not f.name.startswith("known_") or f.name == "known_count"}
    per_entry = {f.name: getattr(rows, f.name)[entries] for f in fields(StatusTable)
                 if f.name.startswith("known_") and f.name != "known_count"}
    return StatusTable(**per_row, **per_entry)


def table_of(msg: StatusRows) -> StatusTable:
    """The table of a ``StatusRows`` message (raises :class:`MalformedRows` when its arrays'
    lengths do not agree)."""
    return table_from_arrays({name: np.asarray(getattr(msg, name)) for name in _ROW_FIELDS + _ENTRY_FIELDS})


_ROW_FIELDS = ("robot_id", "live", "task", "state", "go_home", "x", "y", "theta", "carrying", "work_done",
               "demand_belief", "allocator_data", "known_count")
_ENTRY_FIELDS = ("known_ids", "known_tasks", "known_states", "known_work", "known_heard_step")


def table_from_arrays(a: Mapping[str, np.ndarray]) -> StatusTable:
    """The table of a ``StatusRows`` message's arrays, by field name (new arrays; raises
    :class:`MalformedRows` when their lengths do not agree)."""
    r = len(a["robot_id"])
    if any(len(a[name]) != r for name in ("live", "task", "state", "go_home", "x", "y", "theta", "carrying",
                                          "known_count")):
        raise MalformedRows("row arrays of different lengths")
    if len(a["work_done"]) != N_TASKS * r or len(a["demand_belief"]) != N_TASKS * r \
            or len(a["allocator_data"]) != DATA_SLOTS * r:
        raise MalformedRows("work, belief or data arrays of the wrong length")
    count = a["known_count"].astype(np.int64)
    k = int(count.sum())
    if any(len(a[name]) != k for name in ("known_ids", "known_tasks", "known_states", "known_heard_step")) \
            or len(a["known_work"]) != N_TASKS * k:
        raise MalformedRows("gossip arrays of different lengths")
    pose = np.empty((r, 3))
    pose[:, 0], pose[:, 1], pose[:, 2] = a["x"], a["y"], a["theta"]
    return StatusTable(robot_id=a["robot_id"].astype(np.int64), live=a["live"].astype(bool),
                       task=a["task"].astype(np.int8), state=a["state"].astype(np.uint8).astype(np.int8),
                       go_home=a["go_home"].astype(bool), pose=pose, carrying=a["carrying"].astype(bool),
                       work_done=a["work_done"].astype(np.uint32).reshape(r, N_TASKS),
                       demand_belief=a["demand_belief"].astype(np.float64).reshape(r, N_TASKS),
                       allocator_data=a["allocator_data"].astype(np.float64).reshape(r, DATA_SLOTS),
                       known_count=count, known_ids=a["known_ids"].astype(np.int64),
                       known_tasks=a["known_tasks"].astype(np.int8),
                       known_states=a["known_states"].astype(np.uint8).astype(np.int8),
                       known_work=a["known_work"].astype(np.uint32).reshape(k, N_TASKS),
                       known_heard_step=a["known_heard_step"].astype(np.int64))


def row_arrays(rows: StatusTable) -> dict[str, np.ndarray]:
    """A table's arrays by ``StatusRows`` field name (the inverse of :func:`table_from_arrays`)."""
    return {"robot_id": rows.robot_id, "live": rows.live, "task": rows.task, "state": rows.state,
            "go_home": rows.go_home, "x": rows.pose[:, 0], "y": rows.pose[:, 1], "theta": rows.pose[:, 2],
            "carrying": rows.carrying, "work_done": rows.work_done, "demand_belief": rows.demand_belief,
            "allocator_data": rows.allocator_data, "known_count": rows.known_count, "known_ids": rows.known_ids,
            "known_tasks": rows.known_tasks, "known_states": rows.known_states, "known_work": rows.known_work,
            "known_heard_step": rows.known_heard_step}


class RowsWriter:
    """The CDR bytes of a message type holding a status table (``RobotStatuses``,
    ``RadioDelivery``: its ``statuses`` field), written without rclpy's message classes."""

    def __init__(self, msg_class: Any, field: str = "statuses") -> None:
        self._cdr = CdrWriter(msg_class)
        self._prefix = field + "."

    def write(self, rows: StatusTable, **others: Any) -> bytes:
        """The message of ``rows`` with its other leaves (e.g. ``step``; a seal left out is zeros)."""
        values = {self._prefix + name: value for name, value in row_arrays(rows).items()}
        values.setdefault("seal", _NO_SEAL)
        return self._cdr.write({**values, **others})


_NO_SEAL = np.zeros(32, np.uint8)


class RowsReader:
    """The status table inside a message type's CDR bytes (``RobotStatuses``, ``RadioDelivery``:
    its ``statuses`` field), read without rclpy's message classes (:mod:`aita_allocators.ros.cdr_bytes`)."""

    def __init__(self, msg_class: Any, field: str = "statuses") -> None:
        self._cdr = CdrReader(msg_class)
        self._prefix = field + "."

    def read(self, data: bytes) -> tuple[dict[str, np.ndarray], StatusTable]:
        """The message's other leaves (views of the bytes, e.g. ``step``) and its table;
        raises :class:`MalformedRows` for bytes that are not such a message."""
        try:
            leaves = self._cdr.read(data)
        except MalformedCdr as error:
            raise MalformedRows(f"malformed CDR: {error}") from None
        prefix, at = self._prefix, len(self._prefix)
        rows = {name[at:]: value for name, value in leaves.items() if name.startswith(prefix)}
        return {name: value for name, value in leaves.items() if not name.startswith(prefix)}, table_from_arrays(rows)


def packets_of(rows: StatusTable, roster: int, data_width: int) -> Packets:
    """The broadcasts of the rows as the allocators take them (the inverse of :func:`table`)."""
    packets = Packets.knowing_nobody(rows.robot_id, roster, rows.allocator_data[:, :data_width])
    where = (rows.entry_row, rows.known_ids)
    packets.task[where] = rows.known_tasks
    packets.state[where] = rows.known_states
    packets.work[where] = rows.known_work
    packets.heard[where] = rows.known_heard_step
    return packets
