"""A figure comparing a few recorded runs side by side, from their bags: robots working per
task against the demand (one panel per run), the squared error and the resources processed
(all runs on one axis). Scheduled faults of each run (nest outage, workforce removal, robot
failures) are shaded, so "what happened when the nest died" reads at a glance."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import yaml

from aita_sim.palette import TASK_COLOURS, TASK_LABELS
from aita_sim.palette import allocator_colour as colour
from aita_tools.errors import UserError
from aita_tools.figures.sweep import _save, plt


def _windows(config: dict[str, Any], last_step: int) -> list[tuple[int, int, str]]:
    """(from, to, label) of the scheduled faults in a run's config."""
    faults, workforce = config.get("faults", {}), config.get("workforce", {})
    out = []
    if faults.get("nest_down_at") is not None:
        up = faults.get("nest_up_at")
        out.append((faults["nest_down_at"], up if up is not None else last_step, "nest down"))
    if workforce.get("remove_at") is not None:
        back = workforce.get("return_at")
        out.append((workforce["remove_at"], back if back is not None else last_step, "robots removed"))
    if faults.get("fail_at") is not None:
        out.append((faults["fail_at"], last_step, "robots failed"))
    return out


def compare_runs(folders: list[Path], out: Path) -> Path:
    """Draw the comparison of ``folders`` (run folders) into ``out`` (a PNG path)."""
    from aita_sim.analysis.summary import BagError, read_series

    runs = []
    for folder in folders:
        try:
            series = read_series(folder / "bag")
        except BagError as error:
            raise UserError(str(error)) from None
        config = yaml.safe_load((folder / "config.yaml").read_text()) if (folder / "config.yaml").is_file() else {}
        runs.append((folder, series, config))
    fig, axes = plt.subplots(len(runs) + 2, 1, figsize=(9, 2.6 * (len(runs) + 2)), sharex=True)
    error_axis, processed_axis = axes[-2], axes[-1]
    for axis, (folder, series, config) in zip(axes, runs):
        run = config.get("run", {})
        dt = float(run.get("dt", 0.1))
        name = f"{run.get('allocator', folder.name)} ({folder.name})"
        t = series.steps * dt
        for task in range(3):
            axis.plot(t, series.supply[:, task], color=TASK_COLOURS[task], lw=1, label=f"{TASK_LABELS[task]} workers")
            axis.plot(t, series.demand[:, task], color=TASK_COLOURS[task], lw=1, ls="--", alpha=0.7)
        axis.set_ylabel("robots")
        axis.set_title(f"{name}: workers (solid) vs demand (dashed)", fontsize=10)
        squared = ((series.demand - series.supply) ** 2).sum(axis=1)
        kernel = np.ones(50) / 50
        allocator = str(run.get("allocator", folder.name))
        error_axis.plot(t, np.convolve(squared, kernel, mode="same"), color=colour(allocator), label=name)
        processed_axis.plot(t, series.processed, color=colour(allocator), label=name)
        for axis_ in (axis, error_axis, processed_axis):
            for start, end, label in _windows(config, int(series.steps[-1])):
                axis_.axvspan(start * dt, end * dt, color="#999999", alpha=0.15, lw=0,
                              label=label if axis_ is axis else None)
        axis.grid(alpha=0.3)
        axis.legend(fontsize=7, ncol=4, loc="upper left")
    error_axis.set_yscale("symlog")
    error_axis.set_ylabel("squared error (robots²)")
    error_axis.set_title("Sum over tasks of (demand - workers)², 50-step mean", fontsize=10)
    processed_axis.set_ylabel("resources processed")
    processed_axis.set_xlabel("simulated time (s)")
    for axis in (error_axis, processed_axis):
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
    out.parent.mkdir(parents=True, exist_ok=True)
    return _save(fig, out)


def memory_over_time(csv_path: Path, out: Path) -> Path:
    """Resident memory of every node process of a ROS run against the step (logs/memory.csv)."""
    from aita_tools import resident_memory as memory

    rows = memory.read(csv_path)
    if not rows:
        raise UserError(f"{csv_path}: no samples")
    fig, axis = plt.subplots(figsize=(8, 4))
    for name in sorted({str(r["process"]) for r in rows}):
        mine = [r for r in rows if r["process"] == name]
        axis.plot([r["step"] for r in mine], [r["rss_mib"] for r in mine], label=name, lw=1.2)
    axis.set_xlabel("step")
    axis.set_ylabel("resident memory (MiB)")
    axis.set_ylim(bottom=0)
    axis.set_title("Resident memory of the node processes")
    axis.grid(alpha=0.3)
    axis.legend(fontsize=7, ncol=3)
    out.parent.mkdir(parents=True, exist_ok=True)
    return _save(fig, out)
