"""Figures of a sweep: completion, labour, demand vs workers, squared error, switches,
perception error, distance. One colour per allocator and per task throughout."""
from __future__ import annotations

import csv
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from aita_sim.palette import IDLE_COLOUR, TASK_COLOURS, TASK_LABELS
from aita_sim.palette import allocator_colour as colour
from aita_tools.figures.canvas import plt, smooth, symlog_axis
from aita_tools.figures.canvas import save as _save


def _read(path: Path) -> dict[str, np.ndarray]:
    with path.open() as handle:
        rows = list(csv.DictReader(handle))
    if not rows:
        return {}
    return {key: np.array([float(r[key]) if r[key] not in ("", "nan") else np.nan for r in rows]) for key in rows[0]}


def load_runs(sweep: Path, rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Each ok run's row with its metric series (computed from the bag if missing)."""
    from aita_sim.analysis.metrics import metrics_from_bag

    runs = []
    for row in rows:
        if row.get("status") != "ok":
            continue
        folder = sweep / "runs" / row["name"]
        metrics = folder / "metrics"
        if not (metrics / "timeseries.csv").is_file():
            metrics_from_bag(folder / "bag", metrics, None)
        runs.append({**row, "series": _read(metrics / "timeseries.csv"), "labour": _read(metrics / "labour.csv"),
                     "robots_csv": _read(metrics / "robots.csv") if (metrics / "robots.csv").is_file() else {}})
    return runs


def _groups(runs: list[dict[str, Any]], key: str) -> dict[Any, list[dict[str, Any]]]:
    out: dict[Any, list[dict[str, Any]]] = defaultdict(list)
    for run in runs:
        out[run[key]].append(run)
    return dict(out)


def _mean_curve(runs: list[dict[str, Any]], field: str,
                dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    longest = max(runs, key=lambda r: len(r["series"]["step"]))
    steps = longest["series"]["step"]
    stack = np.full((len(runs), steps.size), np.nan)
    for i, run in enumerate(runs):
        values = run["series"][field]
        stack[i, : values.size] = values
        stack[i, values.size:] = values[-1] if field == "processed" else np.nan
    return steps * dt, np.nanmean(stack, axis=0), np.nanmin(stack, axis=0), np.nanmax(stack, axis=0)


def completion_curves(runs: list[dict[str, Any]], out: Path, dt: float) -> Path:
    """Processed resources over time, one panel per swarm setting, one curve per allocator
    (mean over seeds, band = min..max)."""
    settings = _groups(runs, "setting")
    cols = min(3, len(settings))
    rows = int(np.ceil(len(settings) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(5.5 * cols, 3.8 * rows), squeeze=False)
    for axis, (setting, group) in zip(axes.ravel(), sorted(settings.items(), key=lambda kv: str(kv[0]))):
        for allocator, members in sorted(_groups(group, "allocator").items()):
            t, mean, lo, hi = _mean_curve(members, "processed", dt)
            axis.plot(t, mean, color=colour(allocator), label=f"{allocator} ({len(members)} seeds)")
            axis.fill_between(t, lo, hi, color=colour(allocator), alpha=0.15, lw=0)
        axis.set_title(setting, fontsize=9)
        axis.set_xlabel("simulated time (s)")
        axis.set_ylabel("resources processed")
        axis.grid(alpha=0.3)
        axis.legend(fontsize=7)
    for axis in axes.ravel()[len(settings):]:
        axis.axis("off")
    return _save(fig, out / "completion.png")


def completion_by_robots(runs: list[dict[str, Any]], out: Path) -> Path | None:
    """Completion step against robot count, per allocator (mean and spread over seeds)."""
    counts = {int(r["robots"]) for r in runs}
    if len(counts) < 2:
        return None
    fig, axis = plt.subplots(figsize=(6.5, 4.2))
    for allocator, members in sorted(_groups(runs, "allocator").items()):
        by_n = _groups(members, "robots")
        ns = sorted(int(n) for n in by_n)
        values = [[float(r["completion_step"]) for r in by_n[n] if r.get("completion_step") not in (None, "")]
                  for n in ns]
        means = [np.mean(v) if v else np.nan for v in values]
        spread = [np.std(v) if v else np.nan for v in values]
        axis.errorbar(ns, np.asarray(means, float), yerr=np.asarray(spread, float), color=colour(allocator),
                      marker="o", capsize=3, label=allocator)
    axis.set_xlabel("robots")
    axis.set_ylabel("steps to reach the target")
    axis.set_title("Completion time by swarm size (mean ± sd over seeds)")
    axis.grid(alpha=0.3)
    axis.legend(fontsize=8)
    return _save(fig, out / "completion_by_robots.png")


def _first_seed(members: list[dict[str, Any]]) -> dict[str, Any]:
    return min(members, key=lambda r: int(r["seed"]))


def _panel_per_allocator(runs: list[dict[str, Any]]) -> tuple[Any, list[tuple[Any, str, dict[str, Any]]]]:
    """A figure with one panel per allocator of the first setting, each with its lowest seed's run."""
    by_alloc = _groups([r for r in runs if r["setting"] == runs[0]["setting"]], "allocator")
    fig, axes = plt.subplots(len(by_alloc), 1, figsize=(9, 2.4 * len(by_alloc)), squeeze=False, sharex=True)
    panels = [(axis, allocator, _first_seed(members))
              for axis, (allocator, members) in zip(axes[:, 0], sorted(by_alloc.items()))]
    return fig, panels


def labour_stacks(runs: list[dict[str, Any]], out: Path, dt: float) -> Path:
    """Robots idle and per task over time (one run per allocator, the lowest seed)."""
    fig, panels = _panel_per_allocator(runs)
    for axis, allocator, run in panels:
        labour = run["labour"]
        t = labour["step"] * dt
        layers = [labour["task_foraging"], labour["task_nest_processing"], labour["task_cleaning"], labour["idle"]]
        axis.stackplot(t, layers, colors=[*TASK_COLOURS, IDLE_COLOUR], alpha=0.85,
                       labels=[*TASK_LABELS, "idle or reserve"])
        axis.set_ylabel("robots")
        axis.set_title(f"{allocator}: labour distribution ({runs[0]['setting']})", fontsize=9)
        axis.legend(fontsize=7, loc="upper right")
    panels[-1][0].set_xlabel("simulated time (s)")
    return _save(fig, out / "labour.png")


def demand_vs_workers(runs: list[dict[str, Any]], out: Path, dt: float) -> Path:
    """Demand per task against robots working on it (one run per allocator)."""
    fig, panels = _panel_per_allocator(runs)
    for axis, allocator, run in panels:
        series = run["series"]
        t = series["step"] * dt
        for k, name in enumerate(("foraging", "nest_processing", "cleaning")):
            axis.plot(t, series[f"demand_{name}"], color=TASK_COLOURS[k], lw=1, label=f"demand {TASK_LABELS[k]}")
            axis.plot(t, series[f"working_{name}"], color=TASK_COLOURS[k], lw=1, ls="--", alpha=0.8,
                      label=f"robots on {TASK_LABELS[k]}")
        axis.set_ylabel("resources / robots")
        axis.set_ylim(bottom=min(0, axis.get_ylim()[0]))
        axis.set_title(f"{allocator}: demand (solid) vs robots working (dashed)", fontsize=9)
        axis.legend(fontsize=6, ncol=3, loc="upper right")
    panels[-1][0].set_xlabel("simulated time (s)")
    return _save(fig, out / "demand_vs_workers.png")


def squared_error(runs: list[dict[str, Any]], out: Path, dt: float) -> Path:
    """Sum over tasks of (d - w)^2 over time, per allocator (mean over seeds, 50-step smoothing)."""
    fig, axis = plt.subplots(figsize=(8, 4))
    base = [r for r in runs if r["setting"] == runs[0]["setting"]]
    for allocator, members in sorted(_groups(base, "allocator").items()):
        t, mean, _, _ = _mean_curve(members, "squared_error", dt)
        axis.plot(t, smooth(mean, 50), color=colour(allocator), label=allocator)
    symlog_axis(axis, "squared error (robots²)")
    axis.set_xlabel("simulated time (s)")
    axis.set_title(f"Squared error sum over tasks ({runs[0]['setting']})")
    axis.grid(alpha=0.3)
    axis.legend(fontsize=8)
    return _save(fig, out / "squared_error.png")


def switch_histograms(runs: list[dict[str, Any]], out: Path) -> Path:
    """Task switches per robot (the thesis' count: changes of task label), all seeds pooled, per
    allocator."""
    base = [r for r in runs if r["setting"] == runs[0]["setting"]]
    fig, axis = plt.subplots(figsize=(8, 4))
    for allocator, members in sorted(_groups(base, "allocator").items()):
        values = np.concatenate([m["robots_csv"].get("task_switches", np.zeros(0)) for m in members])
        values = values[~np.isnan(values)]  # bags of an older format did not count them
        axis.hist(values, bins=30, histtype="step", lw=1.5, color=colour(allocator), label=allocator)
    axis.set_xlabel("task switches per robot")
    axis.set_ylabel("robots")
    axis.set_title("Task switches per robot (all seeds)")
    axis.legend(fontsize=8)
    return _save(fig, out / "switches.png")


def perception_by_axis(runs: list[dict[str, Any]], out: Path) -> list[Path]:
    """Mean perception error against each swept radio setting (noise, range), per allocator."""
    made = []
    for key, label in (("radio.p_noise", "p_noise"), ("radio.comm_range", "communication range (m)")):
        swept = [r for r in runs if r.get(key) not in (None, "")]
        if len({r[key] for r in swept}) < 2:
            continue
        fig, axis = plt.subplots(figsize=(6.5, 4))
        for allocator, members in sorted(_groups(swept, "allocator").items()):
            by_value = _groups(members, key)
            xs = sorted(float(v) for v in by_value)
            ys = [np.nanmean([float(r["perception_error_mean"]) if r["perception_error_mean"] not in (None, "")
                              else np.nan for r in by_value[x]]) for x in xs]
            axis.plot(xs, ys, marker="o", color=colour(allocator), label=allocator)
        if key == "radio.comm_range":
            axis.set_xscale("log")
        axis.set_xlabel(label)
        axis.set_ylabel("perception error (resources)")
        axis.set_title(f"Perception error by {label}")
        axis.grid(alpha=0.3)
        axis.legend(fontsize=8)
        made.append(_save(fig, out / f"perception_{label.split()[0]}.png"))
    return made


def distance_bars(runs: list[dict[str, Any]], out: Path) -> Path:
    """Total distance travelled by the swarm, per allocator (mean ± sd over seeds)."""
    base = [r for r in runs if r["setting"] == runs[0]["setting"]]
    groups = sorted(_groups(base, "allocator").items())
    fig, axis = plt.subplots(figsize=(7, 4))
    for i, (allocator, members) in enumerate(groups):
        values = [float(m["total_distance_m"]) for m in members]
        axis.bar(i, np.mean(values), yerr=np.std(values), color=colour(allocator), capsize=4)
    axis.set_xticks(range(len(groups)), [g for g, _ in groups])
    axis.set_ylabel("total distance (m)")
    axis.set_title(f"Distance travelled by the swarm ({runs[0]['setting']})")
    return _save(fig, out / "distance.png")


def plot_sweep(sweep: Path, rows: list[dict[str, Any]], dt: float, out: Path | None = None) -> list[Path]:
    """Every figure of a sweep into ``out`` (default SWEEP/figures/)."""
    runs = load_runs(sweep, rows)
    if not runs:
        from aita_tools.errors import UserError

        raise UserError(f"{sweep}: no finished runs to plot")
    for run in runs:
        extra = [k for k in run if k.startswith(("radio.", "demand.", "arena.", "robot."))]
        run["setting"] = f"{run['robots']} robots" + "".join(f", {k}={run[k]}" for k in sorted(extra))
    # Draw the richest setting first: the one with the most allocators.
    counts = _groups(runs, "setting")
    first = max(counts, key=lambda s: (len({r["allocator"] for r in counts[s]}), s == "40 robots"))
    runs.sort(key=lambda r: r["setting"] != first)
    out = sweep / "figures" if out is None else out
    out.mkdir(parents=True, exist_ok=True)
    made = [completion_curves(runs, out, dt), labour_stacks(runs, out, dt), demand_vs_workers(runs, out, dt),
            squared_error(runs, out, dt), switch_histograms(runs, out), distance_bars(runs, out)]
    by_robots = completion_by_robots(runs, out)
    if by_robots:
        made.append(by_robots)
    made.extend(perception_by_axis(runs, out))
    return made
