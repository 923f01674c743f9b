"""The run summary (``summary.json``), computed from the bag.

Reads the bag once: demand and supply and radio counts (recorded every step), robot
statuses (every ``record.status_every`` steps) and the last world snapshot (only that one
is decoded).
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


def read_series(bag: Path) -> RunSeries:
    """Every series the summary needs, from a bag folder."""
    bag = Path(bag)
    if not (bag / "metadata.yaml").is_file():
        raise BagError(f"{bag}: not a rosbag2 folder (no metadata.yaml)")
    steps, demand, supply, processed = [], [], [], []
    radio = {"sent": 0, "lost": 0, "out_of_range": 0, "dropped_capacity": 0, "delivered": 0}
    beliefs: dict[int, list[np.ndarray]] = {}
    doing: dict[int, list[tuple[int, int]]] = {}
    radio_rows: list[list[int]] = []
    nest: dict[int, np.ndarray] = {}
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
                msg: Any = reader.deserialize(raw, connection.msgtype)
                if topic == topics.DEMAND_SUPPLY:
                    steps.append(msg.step)
                    demand.append(np.asarray(msg.demand, np.float64))
                    supply.append(np.asarray(msg.supply, np.float64))
                    processed.append(msg.processed)
                elif topic == topics.RADIO_STATS:
                    for key in radio:
                        radio[key] += int(getattr(msg, key))
                    radio_rows.append([msg.step] + [int(getattr(msg, key)) for key in radio])
                elif topic == topics.NEST_VIEW:
                    nest[msg.step] = np.asarray(msg.demand, np.float64)
                elif _STATUS.match(topic):
                    beliefs.setdefault(msg.step, []).append(np.asarray(msg.demand_belief, np.float64))
                    doing.setdefault(msg.step, []).append((int(msg.task), int(msg.state)))
            if last_snapshot is not None:
                final = reader.deserialize(last_snapshot[2], last_snapshot[1].msgtype)
    except BagError:
        raise
    except Exception as error:  # noqa: BLE001 - rosbags raises many kinds for broken files
        raise BagError(f"{bag}: cannot read the bag: {error}") from None
    if not steps:
        raise BagError(f"{bag}: no {topics.DEMAND_SUPPLY} messages: not a run of this platform")
    order = np.argsort(steps, kind="stable")
    steps_a = np.asarray(steps)[order]
    demand_a, supply_a = np.asarray(demand)[order], np.asarray(supply)[order]
    truth = {int(s): d for s, d in zip(steps_a, demand_a)}
    status_steps = np.array(sorted(s for s in beliefs if s in truth), np.int64)
    errors = []
    for s in status_steps:
        rows = np.abs(np.asarray(beliefs[s]) - truth[int(s)]).sum(axis=1)
        rows = rows[~np.isnan(rows)]
        errors.append(rows.mean() if rows.size else np.nan)
    nest_steps = sorted(s for s in nest if s in truth)
    labour_task = np.zeros((status_steps.size, 1 + N_TASKS))
    labour_state = np.zeros((status_steps.size, N_STATES))
    for row, s in enumerate(status_steps):
        for task, state in doing[int(s)]:
            working = state >= FIRST_WORKING_STATE and task >= 0
            labour_task[row, task + 1 if working else 0] += 1
            labour_state[row, state] += 1
    radio_steps = np.asarray(sorted(radio_rows), np.float64).reshape(-1, 6)
    return RunSeries(steps=steps_a, demand=demand_a, supply=supply_a, processed=np.asarray(processed)[order],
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
