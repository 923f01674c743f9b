"""The run summary (``summary.json``), computed from the bag.

Reads the bag once: demand and supply and radio counts (recorded every step), robot
statuses (every ``record.status_every`` steps) and the last world snapshot (only that one
is decoded). Each type's messages are read as columns at once
(:class:`aita_sim.recording.cdr_columns.ColumnReader`, from the bag's own definitions), not
decoded one by one: a 60,000-step run's bag in 1.0 s instead of 2.6.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader

from aita_allocators import graph as topics
from aita_allocators.core.vocabulary import FIRST_WORKING_STATE, N_STATES, N_TASKS
from aita_sim.recording.cdr_columns import ColumnReader, UnsupportedLayout

_STATUS = re.compile(r"^/robot_(\d+)/status$")


class BagError(ValueError):
    """The folder is not a readable run bag."""


@dataclass
class RunSeries:
    """The time series of a run, as arrays."""

    steps: np.ndarray  # [T]
    demand: np.ndarray  # [T, 3] true demand
    supply: np.ndarray  # [T, 3] robots working per task
    processed: np.ndarray  # [T]
    radio: dict[str, int]  # totals
    status_steps: np.ndarray  # [S] steps with recorded statuses
    belief_error: np.ndarray  # [S] mean over robots of sum_t |belief - truth| (NaN: no belief)
    nest_error: np.ndarray  # [S'] the nest's sum_t |view - truth| (CAITA)
    final: Any = None  # the last WorldSnapshot
    labour_task: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))  # [S, idle + 3 tasks]
    labour_state: np.ndarray = field(default_factory=lambda: np.zeros((0, 5)))  # [S, AITA states]
    radio_steps: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))  # [R, step + 5 counts]


_SUMMARY_TOPICS = {topics.DEMAND_SUPPLY, topics.RADIO_STATS, topics.SNAPSHOT, topics.NEST_VIEW}
_RADIO_COUNTS = ("sent", "lost", "out_of_range", "dropped_capacity", "delivered")


def _columns(reader: Any, msgtype: str, messages: list[bytes | memoryview]) -> Any:
    """The fields of many messages of a type, by name, an array each: read as columns where
    the fields the summary reads sit before the first sequence (every layout this platform
    wrote), else decoded one message at a time."""
    try:
        return ColumnReader(reader.typestore, msgtype).read(messages)
    except (UnsupportedLayout, ValueError):
        decoded = [reader.deserialize(raw, msgtype) for raw in messages]
        names = [name for name, _ in reader.typestore.fielddefs[msgtype][1]]
        return {name: np.asarray([getattr(msg, name) for msg in decoded]) for name in names
                if not hasattr(getattr(decoded[0], name), "__dataclass_fields__")}


def read_series(bag: Path) -> RunSeries:
    """Every series the summary needs, from a bag folder."""
    bag = Path(bag)
    if not (bag / "metadata.yaml").is_file():
        raise BagError(f"{bag}: not a rosbag2 folder (no metadata.yaml)")
    raws: dict[str, list[bytes | memoryview]] = {topics.DEMAND_SUPPLY: [], topics.RADIO_STATS: [], topics.NEST_VIEW: [],
                                                 "status": []}
    msgtypes: dict[str, str] = {}
    final: Any = None
    try:
        with AnyReader([bag]) as reader:
            # Only the topics the summary reads (the viewers' markers are most of a bag's bytes).
            wanted = [c for c in reader.connections if c.topic in _SUMMARY_TOPICS or _STATUS.match(c.topic)]
            last_snapshot: tuple[int, Any, bytes] | None = None
            for connection, stamp, raw in reader.messages(connections=wanted):
                topic = connection.topic
                if topic == topics.SNAPSHOT:
                    # Only the last one is read (its counters are cumulative): decoded at the end.
                    if last_snapshot is None or stamp >= last_snapshot[0]:
                        last_snapshot = (stamp, connection, raw)
                    continue
                kind = topic if topic in raws else "status"
                raws[kind].append(raw)
                msgtypes[kind] = connection.msgtype
            # Each type's messages read at once, in the order the bag holds them.
            columns = {kind: _columns(reader, msgtypes[kind], messages) for kind, messages in raws.items() if messages}
            if last_snapshot is not None:
                final = reader.deserialize(last_snapshot[2], last_snapshot[1].msgtype)
    except BagError:
        raise
    except Exception as error:  # noqa: BLE001 - rosbags raises many kinds for broken files
        raise BagError(f"{bag}: cannot read the bag: {error}") from None
    if topics.DEMAND_SUPPLY not in columns:
        raise BagError(f"{bag}: no {topics.DEMAND_SUPPLY} messages: not a run of this platform")
    ds = columns[topics.DEMAND_SUPPLY]
    steps = ds["step"].astype(np.int64)
    order = np.argsort(steps, kind="stable")
    steps_a = steps[order]
    demand_a, supply_a = ds["demand"].astype(np.float64)[order], ds["supply"].astype(np.float64)[order]
    truth = {int(s): d for s, d in zip(steps_a, demand_a)}
    radio = dict.fromkeys(_RADIO_COUNTS, 0)
    radio_rows = np.zeros((0, 6), np.int64)
    if topics.RADIO_STATS in columns:
        counts = columns[topics.RADIO_STATS]
        radio = {key: int(counts[key].astype(np.int64).sum()) for key in _RADIO_COUNTS}
        radio_rows = np.stack([counts[key].astype(np.int64) for key in ("step", *_RADIO_COUNTS)], axis=1)
        radio_rows = radio_rows[np.lexsort(radio_rows.T[::-1])]  # sorted as rows: by step, then the counts
    nest: dict[int, np.ndarray] = {}
    if topics.NEST_VIEW in columns:
        view = columns[topics.NEST_VIEW]
        nest = {int(s): d for s, d in zip(view["step"].tolist(), view["demand"].astype(np.float64))}
    statuses = columns.get("status")
    status_of = statuses["step"].astype(np.int64) if statuses is not None else np.zeros(0, np.int64)
    status_steps = np.array(sorted(s for s in set(status_of.tolist()) if s in truth), np.int64)
    errors = []
    labour_task = np.zeros((status_steps.size, 1 + N_TASKS))
    labour_state = np.zeros((status_steps.size, N_STATES))
    if statuses is not None and status_steps.size:
        by_step = np.argsort(status_of, kind="stable")  # each step's statuses in the bag's order
        bounds = np.searchsorted(status_of[by_step], status_steps, side="left"), \
            np.searchsorted(status_of[by_step], status_steps, side="right")
        belief = statuses["demand_belief"].astype(np.float64)
        for s, lo, hi in zip(status_steps.tolist(), *bounds):
            rows = np.abs(belief[by_step[lo:hi]] - truth[s]).sum(axis=1)
            rows = rows[~np.isnan(rows)]
            errors.append(rows.mean() if rows.size else np.nan)
        counted = np.isin(status_of, status_steps)
        row_of = np.searchsorted(status_steps, status_of[counted])
        task, state = statuses["task"].astype(np.int64)[counted], statuses["state"].astype(np.int64)[counted]
        working = (state >= FIRST_WORKING_STATE) & (task >= 0)
        np.add.at(labour_task, (row_of, np.where(working, task + 1, 0)), 1)
        np.add.at(labour_state, (row_of, state), 1)
    nest_steps = sorted(s for s in nest if s in truth)
    radio_steps = radio_rows.astype(np.float64).reshape(-1, 6)
    return RunSeries(steps=steps_a, demand=demand_a, supply=supply_a, processed=ds["processed"].astype(np.int64)[order],
                     radio=radio, status_steps=status_steps, belief_error=np.asarray(errors),
                     nest_error=np.asarray([np.abs(nest[s] - truth[s]).sum() for s in nest_steps]), final=final,
                     labour_task=labour_task, labour_state=labour_state, radio_steps=radio_steps)


def _mean_or_none(values: np.ndarray) -> float | None:
    values = values[~np.isnan(values)] if values.size else values
    return float(values.mean()) if values.size else None


def robot_counts(final: Any, *names: str) -> np.ndarray | None:
    """A per-robot array of the last snapshot by the first of ``names`` it has (a bag of an
    older format names it differently, or lacks it: None)."""
    for name in names:
        if final is not None and hasattr(final, name):
            return np.asarray(getattr(final, name), np.float64)
    return None


def _robot_mean(final: Any, *names: str) -> float | None:
    values = robot_counts(final, *names)
    return float(values.mean()) if values is not None and values.size else None


def summarise(series: RunSeries, target: int | None) -> dict[str, Any]:
    """The summary's metrics (the engine adds robots, allocator, seed, engine, wall_s)."""
    reached = np.flatnonzero(series.processed >= target) if target else np.zeros(0, np.int64)
    squared = ((series.demand - series.supply) ** 2).sum(axis=1)
    final = series.final
    perception = series.nest_error if series.nest_error.size else series.belief_error
    return {
        "completion_step": int(series.steps[reached[0]]) if reached.size else None,
        "processed": int(series.processed[-1]),
        "mean_squared_error": float(squared.mean()),
        # As the thesis sampled it: every 10th step.
        "mean_squared_error_10": float(squared[series.steps % 10 == 0].mean()) if (series.steps % 10 == 0).any()
        else None,
        "total_distance_m": float(np.sum(np.asarray(final.robot_distance, np.float64))) if final else None,
        "task_switches_mean": _robot_mean(final, "robot_task_changes"),
        "activity_changes_mean": _robot_mean(final, "robot_activity_changes", "robot_switches"),
        "perception_error_mean": _mean_or_none(perception),
        "messages": dict(series.radio),
        "steps": int(series.steps[-1]),
    }


def summary_from_bag(bag: Path, target: int | None) -> dict[str, Any]:
    """Read a bag and summarise it."""
    return summarise(read_series(bag), target)
