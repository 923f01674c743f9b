"""``aita metrics``: every metric of a run from its bag alone, as CSV time series and JSON.

Files written: ``timeseries.csv`` (per step: processed, demand and robots working per task,
squared error), ``labour.csv`` (per status step: robots idle and per task, robots per AITA
state, perception error), ``robots.csv`` (per robot: distance, task switches as the thesis
counted them, activity changes; empty where an older bag lacks them), ``radio.csv``
(per step: the radio's counts) and ``summary.json`` (the same numbers as the run's own).
"""
from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import numpy as np

from aita_allocators.core.vocabulary import STATE_NAMES, TASK_NAMES
from aita_sim.analysis.summary import RunSeries, read_series, robot_counts, summarise


def _write_csv(path: Path, header: list[str], rows: Any) -> None:
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        writer.writerows(rows)


def _count(value: float) -> int | str:
    return "" if np.isnan(value) else int(value)


def write_metrics(series: RunSeries, target: int | None, out: Path) -> dict[str, Any]:
    """Write every metric file into ``out``; returns the summary."""
    out.mkdir(parents=True, exist_ok=True)
    squared = ((series.demand - series.supply) ** 2).sum(axis=1)
    _write_csv(out / "timeseries.csv",
               ["step", "processed"] + [f"demand_{t}" for t in TASK_NAMES] + [f"working_{t}" for t in TASK_NAMES]
               + ["squared_error"],
               ([int(s), int(p), *d, *w, e] for s, p, d, w, e in
                zip(series.steps, series.processed, series.demand, series.supply.astype(int), squared)))
    perception = series.nest_error if series.nest_error.size == series.status_steps.size and series.nest_error.size \
        else series.belief_error
    _write_csv(out / "labour.csv",
               ["step", "idle"] + [f"task_{t}" for t in TASK_NAMES] + [f"state_{s}" for s in STATE_NAMES]
               + ["perception_error"],
               ([int(s), *lt.astype(int), *ls.astype(int), pe] for s, lt, ls, pe in
                zip(series.status_steps, series.labour_task, series.labour_state, perception)))
    if series.final is not None:
        distance = np.asarray(series.final.robot_distance, np.float64)
        missing = np.full(distance.shape[0], np.nan)
        switches = robot_counts(series.final, "robot_task_changes")
        changes = robot_counts(series.final, "robot_activity_changes", "robot_switches")
        _write_csv(out / "robots.csv", ["robot", "distance_m", "task_switches", "activity_changes"],
                   ([i, float(d), _count(k), _count(c)] for i, (d, k, c) in
                    enumerate(zip(distance, missing if switches is None else switches,
                                  missing if changes is None else changes))))
    _write_csv(out / "radio.csv", ["step", "sent", "lost", "out_of_range", "dropped_capacity", "delivered"],
               series.radio_steps.astype(int).tolist())
    summary = summarise(series, target)
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def metrics_from_bag(bag: Path, out: Path, target: int | None) -> dict[str, Any]:
    """Read a bag and write its metrics."""
    return write_metrics(read_series(bag), target, out)
