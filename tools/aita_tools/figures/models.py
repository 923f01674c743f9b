"""Figures that compare world models: the same allocators in two sweeps (the default model and
the thesis profile, ``aita plot SWEEP_A SWEEP_B``), and what each mechanism switched on alone
does (the one-mechanism groups of a sweep)."""
from __future__ import annotations

import re
import textwrap
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from aita_tools.figures.canvas import plt, save
from aita_tools.report_command import setting_of

# Experiment 2's settings mark its rows (experiment 1 runs to a completion target).
_EXPERIMENT_2 = "run.max_steps=30000"
_MODEL_COLOURS = ("#4c72b0", "#dd8452", "#55a868", "#c44e52")


def experiment_of(row: dict[str, Any]) -> str:
    """``exp1`` (the baseline of experiment 1), ``exp2``, or the settings of a one-mechanism
    group (what it switches on)."""
    setting = setting_of(row)
    if _EXPERIMENT_2 in setting:
        return "exp2"
    extra = setting.split(" ", 1)[1] if " " in setting else ""
    return extra or "exp1"


def _values(rows: list[dict[str, Any]], key: str) -> dict[tuple[str, str], list[float]]:
    out: dict[tuple[str, str], list[float]] = defaultdict(list)
    for row in rows:
        if row.get("status") == "ok" and row.get(key) not in (None, ""):
            out[(experiment_of(row), row["allocator"])].append(float(row[key]))
    return out


def _bars(axis: Any, models: list[tuple[str, list[dict[str, Any]]]], experiment: str, key: str, title: str,
          log: bool = False) -> None:
    allocators = sorted({r["allocator"] for _, rows in models for r in rows if experiment_of(r) == experiment})
    width = 0.8 / max(len(models), 1)
    for m, (name, rows) in enumerate(models):
        values = _values(rows, key)
        x = np.arange(len(allocators)) + (m - (len(models) - 1) / 2) * width
        means, lows, highs = (np.array([stat(values[(experiment, a)]) if values[(experiment, a)] else np.nan
                                        for a in allocators]) for stat in (np.mean, np.min, np.max))
        error = np.array([means - lows, highs - means])
        axis.bar(x, means, width, yerr=error, capsize=3, color=_MODEL_COLOURS[m % len(_MODEL_COLOURS)], label=name)
    axis.set_xticks(np.arange(len(allocators)), allocators)
    axis.set_title(title, fontsize=10)
    if log:
        axis.set_yscale("log")
    axis.grid(axis="y", alpha=0.3)


def model_comparison(sweeps: list[Path], names: list[str], out: Path) -> Path:
    """Experiment 1's completion step and experiment 2's squared error and task switches per
    allocator, one bar per sweep (mean over seeds, whiskers: the range)."""
    from aita_tools.report_command import load_sweep

    models = [(name, load_sweep(sweep)[0]) for sweep, name in zip(sweeps, names)]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    _bars(axes[0], models, "exp1", "completion_step", "Experiment 1: steps to process 150 resources")
    _bars(axes[1], models, "exp2", "mean_squared_error", "Experiment 2: mean squared error (log)", log=True)
    _bars(axes[2], models, "exp2", "task_switches_mean", "Experiment 2: task switches per robot (thesis count, log)",
          log=True)
    axes[0].set_ylabel("steps")
    axes[0].legend(fontsize=9)
    return save(fig, out)


def ablation(sweep: Path, out: Path) -> Path:
    """Experiment 1's completion step per allocator of the one-mechanism groups, beside the
    baseline (each mechanism alone, on the default model)."""
    from aita_tools.report_command import load_sweep

    rows = [r for r in load_sweep(sweep)[0] if experiment_of(r) != "exp2"]
    values = _values(rows, "completion_step")
    counts: dict[tuple[str, str], int] = defaultdict(int)
    for row in rows:
        counts[(experiment_of(row), row["allocator"])] += 1
    allocators = sorted({a for (e, a) in counts if e != "exp1"})
    settings = ["exp1"] + sorted({e for (e, a) in counts if e != "exp1"})
    fig, axis = plt.subplots(figsize=(10, 0.28 * len(settings) * len(allocators) + 1.6))
    height = 0.8 / len(allocators)
    for a, allocator in enumerate(allocators):
        y = np.arange(len(settings)) + (a - (len(allocators) - 1) / 2) * height
        means = np.array([np.mean(values[(s, allocator)]) if values[(s, allocator)] else np.nan for s in settings])
        axis.barh(y, means, height, color=_MODEL_COLOURS[a % len(_MODEL_COLOURS)], label=allocator)
        for yy, s, m in zip(y, settings, means):
            done, total = len(values[(s, allocator)]), counts[(s, allocator)]
            if total and done < total:
                axis.text(0.0 if np.isnan(m) else float(m), yy, f"  {done}/{total} done", va="center", fontsize=7)
    labels = ["default model" if s == "exp1" else
              textwrap.fill(re.sub(r"allocators\.\w+\.|aita\.feedback\.|aita\.|robot\.|stages\.", "", s)
                            .replace(",", ", "), 42) for s in settings]
    axis.set_yticks(np.arange(len(settings)), labels, fontsize=8)
    axis.invert_yaxis()
    axis.set_xlabel("steps to process 150 resources (mean of the seeds that finished)")
    axis.set_title("Experiment 1, one thesis mechanism at a time (40 robots)")
    axis.grid(axis="x", alpha=0.3)
    axis.legend(fontsize=9, loc="lower right")
    return save(fig, out)
