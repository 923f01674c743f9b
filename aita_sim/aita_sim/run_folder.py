"""A run writes one folder: ``bag/`` (rosbag2: metadata.yaml + .mcap), ``summary.json``
(computed from the bag), ``config.yaml`` (the resolved config) and ``figures/``."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import yaml

from aita_allocators.ros.pinning import read_rejections
from aita_sim.analysis.summary import RunSeries, read_series, summarise
from aita_sim.config import Experiment

BAG = "bag"
SUMMARY = "summary.json"
CONFIG = "config.yaml"
FIGURES = "figures"


def prepare(out: Path, exp: Experiment) -> Path:
    """Create the folder (it must not hold a bag yet) and save the resolved config."""
    out = Path(out)
    if (out / BAG).exists():
        raise FileExistsError(f"{out / BAG} already exists: choose another --out or remove it")
    out.mkdir(parents=True, exist_ok=True)
    (out / CONFIG).write_text(yaml.safe_dump(dict(exp.raw), sort_keys=False))
    return out / BAG


def write_summary(out: Path, exp: Experiment, engine: str, wall_s: float, interrupted: bool = False,
                  series: RunSeries | None = None) -> dict[str, Any]:
    """Compute the summary from the bag (or from its ``series``, already read) and write
    summary.json (``interrupted``: of the part of the run that ran before a signal stopped it)."""
    series = read_series(Path(out) / BAG) if series is None else series
    summary = summarise(series, exp.run.target_processed)
    summary.update({"wall_s": round(wall_s, 3), "robots": exp.run.robots, "allocator": exp.run.allocator,
                    "seed": exp.run.seed, "engine": engine,
                    # Messages the run's processes dropped, per topic (foreign, malformed or stale).
                    "rejected": read_rejections(Path(out))})
    if interrupted:
        summary["interrupted"] = True
    (Path(out) / SUMMARY).write_text(json.dumps(summary, indent=2))
    return summary
