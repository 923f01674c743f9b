"""``aita report SWEEP``: one Markdown page with the settings, the tables and the figures,
readable without the tool (figures are relative links into SWEEP/figures/)."""
from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from aita_tools.errors import UserError

METRICS = [("completion_step", "completion step", "{:.0f}"), ("mean_squared_error", "mean squared error", "{:.1f}"),
           ("mean_squared_error_10", "squared error, every 10th step", "{:.1f}"),
           ("total_distance_m", "distance (m)", "{:.0f}"), ("task_switches_mean", "task switches per robot", "{:.1f}"),
           ("activity_changes_mean", "activity changes per robot", "{:.1f}"),
           ("perception_error_mean", "perception error", "{:.2f}")]


def load_sweep(folder: Path) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """The results rows and the sweep's config."""
    results = folder / "results.json"
    if not results.is_file():
        raise UserError(f"{folder}: not a sweep folder (no results.json; run 'aita sweep' first)")
    config = yaml.safe_load((folder / "sweep.yaml").read_text()) if (folder / "sweep.yaml").is_file() else {}
    return json.loads(results.read_text()), config


def _cell(values: list[float | None], fmt: str) -> str:
    clean = [v for v in values if v is not None and not (isinstance(v, float) and np.isnan(v))]
    if not clean:
        return "-"
    text = fmt.format(np.mean(clean))
    if len(clean) > 1:
        text += " ± " + fmt.format(np.std(clean))
    if len(clean) < len(values):
        text += f" ({len(clean)}/{len(values)})"
    return text


def table(rows: list[dict[str, Any]]) -> tuple[str, list[tuple[str, float, float]]]:
    """The per-configuration table (mean ± sd over seeds) and the ranking data."""
    groups: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for row in rows:
        if row.get("status") == "ok":
            groups[row["label"]].append(row)
    lines = ["| configuration | runs | " + " | ".join(m[1] for m in METRICS) + " |",
             "|---|---|" + "---|" * len(METRICS)]
    ranking = []
    for label in sorted(groups):
        members = groups[label]
        cells = [_cell([m.get(key) for m in members], fmt) for key, _, fmt in METRICS]
        lines.append(f"| {label} | {len(members)} | " + " | ".join(cells) + " |")
        done = [m["completion_step"] for m in members if m.get("completion_step") is not None]
        ranking.append((label, float(np.mean(done)) if len(done) == len(members) else float("inf"),
                        float(np.mean([m["mean_squared_error"] for m in members]))))
    return "\n".join(lines), ranking


def setting_of(row: dict[str, Any]) -> str:
    """A run's configuration without its allocator: robots and the swept settings."""
    return row["label"].split(" ", 1)[1] if " " in row["label"] else row["label"]


def pivots(rows: list[dict[str, Any]]) -> str:
    """Allocators (rows) across settings (columns), one table per headline metric; empty when
    the sweep has a single setting or a single allocator."""
    ok = [r for r in rows if r.get("status") == "ok"]
    settings = sorted({setting_of(r) for r in ok}, key=lambda t: (len(t), t))
    allocators = sorted({r["allocator"] for r in ok})
    if len(settings) < 2 or len(allocators) < 2:
        return ""
    out = ["## Allocators across settings (mean over seeds)", "",
           "Settings: " + "; ".join(f"**S{i + 1}** = {s}" for i, s in enumerate(settings)) + ".", ""]
    across = ("completion_step", "mean_squared_error", "mean_squared_error_10", "task_switches_mean")
    for key, title, fmt in [m for m in METRICS if m[0] in across]:
        out += [f"### {title}", "", "| allocator | " + " | ".join(f"S{i + 1}" for i in range(len(settings))) + " |",
                "|---|" + "---|" * len(settings)]
        for allocator in allocators:
            cells = []
            for setting in settings:
                members = [r for r in ok if r["allocator"] == allocator and setting_of(r) == setting]
                values = [m.get(key) for m in members]
                done = [v for v in values if v is not None]
                if not members:
                    cells.append("")
                elif not done:
                    # Runs without a target never "complete"; that is not a failure.
                    cells.append("-" if "target_processed=None" in setting else "never")
                else:
                    share = "" if len(done) == len(values) else f" ({len(done)}/{len(values)})"
                    cells.append(fmt.format(np.mean(done)) + share)
            out.append(f"| {allocator} | " + " | ".join(cells) + " |")
        out.append("")
    return "\n".join(out)


def write_report(folder: Path) -> Path:
    """Write SWEEP/report.md (and the figures if missing)."""
    rows, config = load_sweep(folder)
    from aita_tools.figures.sweep import plot_sweep

    dt = float(config.get("run", {}).get("dt", 0.1))
    figures = plot_sweep(folder, rows, dt)
    text, ranking = table(rows)
    failed = [r for r in rows if r.get("status") != "ok"]
    ranked = sorted(ranking, key=lambda r: (r[1], r[2]))
    lines = [f"# Sweep report: {folder.name}", "",
             f"{len(rows)} runs, {len(rows) - len(failed)} finished, {len(failed)} failed.", "",
             "## Settings", "", "```yaml",
             yaml.safe_dump({k: config[k] for k in ("run", "demand", "radio", "workforce", "sweep") if k in config},
                            sort_keys=False).strip(), "```", "",
             "## Results (mean ± sd over seeds)", "", text, "",
             pivots(rows),
             "## Ranking", "",
             "By completion step (configurations that did not always complete last), then mean squared error:", ""]
    for i, (label, completion, mse) in enumerate(ranked, 1):
        shown = "did not always complete" if completion == float("inf") else f"{completion:.0f} steps"
        lines.append(f"{i}. {label}: {shown}, mean squared error {mse:.1f}")
    if failed:
        lines += ["", "## Failed runs", ""] + [f"- {r['name']}: {r.get('error', '')}" for r in failed]
    lines += ["", "## Figures", ""]
    for figure in figures:
        lines += [f"![{figure.stem}](figures/{figure.name})", ""]
    path = folder / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path


def main(args: argparse.Namespace) -> int:
    """Write the report and say where it is."""
    print(write_report(Path(args.sweep)))
    return 0
