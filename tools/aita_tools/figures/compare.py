"""A figure comparing a few recorded runs side by side, from their bags: robots working per
task against the demand (one panel per run), the squared error and the resources processed
(all runs on one axis). Scheduled faults of each run (nest outage, workforce removal, robot
failures) are shaded, so "what happened when the nest died" reads at a glance."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from aita_sim.palette import TASK_COLOURS, TASK_LABELS
from aita_sim.palette import allocator_colour as colour
from aita_tools.errors import UserError
from aita_tools.figures.canvas import plt, save, smooth, symlog_axis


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


def _flat(config: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in config.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flat(value, name + "."))
        else:
            out[name] = value
    return out


def run_labels(folders: list[Path], configs: list[dict[str, Any]]) -> list[str]:
    """One label per run: its folder name, its allocator, and the settings in which the runs
    differ (at most three; two runs of one allocator must not read alike)."""
    flat = [_flat(c) for c in configs]
    keys = sorted({k for f in flat for k in f})
    differing = [k for k in keys if k != "run.allocator" and len({repr(f.get(k)) for f in flat}) > 1]
    labels = []
    for folder, values in zip(folders, flat):
        settings = ", ".join(f"{k.split('.')[-1]}={values.get(k)}" for k in differing[:3])
        allocator = values.get("run.allocator", "?")
        labels.append(f"{folder.name}: {allocator}" + (f" ({settings})" if settings else ""))
    return labels


_STYLES = ("-", "--", ":", "-.")


def run_styles(allocators: list[str]) -> list[tuple[str, str]]:
    """(colour, line style) per run: the allocator's colour when every run has its own
    allocator, else a colour per run; line styles cycle so print in grey still tells them apart."""
    if len(set(allocators)) == len(allocators):
        colours = [colour(a) for a in allocators]
    else:
        cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        colours = [cycle[i % len(cycle)] for i in range(len(allocators))]
    return [(c, _STYLES[i % len(_STYLES)]) for i, c in enumerate(colours)]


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
    labels = run_labels([r[0] for r in runs], [r[2] for r in runs])
    styles = run_styles([str(r[2].get("run", {}).get("allocator", r[0].name)) for r in runs])
    fig, axes = plt.subplots(len(runs) + 2, 1, figsize=(11, 2.6 * (len(runs) + 2)), sharex=True)
    error_axis, processed_axis = axes[-2], axes[-1]
    for axis, (_folder, series, config), name, (line_colour, line_style) in zip(axes, runs, labels, styles):
        dt = float(config.get("run", {}).get("dt", 0.1))
        t = series.steps * dt
        for task in range(3):
            axis.plot(t, series.supply[:, task], color=TASK_COLOURS[task], lw=1, label=f"{TASK_LABELS[task]} working")
            axis.plot(t, series.demand[:, task], color=TASK_COLOURS[task], lw=1, ls="--", alpha=0.7,
                      label=f"{TASK_LABELS[task]} demand")
        axis.set_ylabel("robots")
        axis.set_title(f"{name}: robots working (solid) and demand (dashed)", fontsize=10, loc="left")
        squared = ((series.demand - series.supply) ** 2).sum(axis=1)
        error_axis.plot(t, smooth(squared, 50), color=line_colour, ls=line_style, lw=1.2, label=name)
        processed_axis.plot(t, series.processed, color=line_colour, ls=line_style, lw=1.4, label=name)
        for axis_ in (axis, error_axis, processed_axis):
            for start, end, label in _windows(config, int(series.steps[-1])):
                axis_.axvspan(start * dt, end * dt, color="#999999", alpha=0.15, lw=0,
                              label=label if axis_ is axis else None)
        axis.grid(alpha=0.3)
        axis.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    symlog_axis(error_axis, "robots²")
    error_axis.set_title("squared error: sum over tasks of (demand - robots working)², 50-step mean", fontsize=10,
                         loc="left")
    processed_axis.set_ylabel("resources")
    processed_axis.set_title("resources processed (in the waste area)", fontsize=10, loc="left")
    processed_axis.set_xlabel("simulated time (s)")
    for axis in (error_axis, processed_axis):
        axis.grid(alpha=0.3)
        axis.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    out.parent.mkdir(parents=True, exist_ok=True)
    return save(fig, out)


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
    axis.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    out.parent.mkdir(parents=True, exist_ok=True)
    return save(fig, out)
