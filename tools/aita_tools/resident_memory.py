"""Resident memory of a run's node processes over time (the ROS engine's load record).

A background thread reads ``VmRSS`` of every live child from ``/proc`` every few seconds and
appends one row per process to ``logs/memory.csv``: wall seconds since start, the world's last
reported step, the process's role, its resident memory in MiB.
"""
from __future__ import annotations

import csv
import subprocess
import threading
import time
from collections.abc import Callable, Mapping
from pathlib import Path

FIELDS = ("wall_s", "step", "process", "rss_mib")


def rss_mib(pid: int) -> float | None:
    """Resident set size of a process in MiB, or None once it is gone."""
    try:
        with open(f"/proc/{pid}/status") as status:
            for line in status:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


class ResidentMemorySampler:
    """Samples the processes of a node set until stopped; rows go straight to disk."""

    def __init__(self, processes: Mapping[str, subprocess.Popen[bytes]], path: Path, every_s: float,
                 step: Callable[[], int]) -> None:
        self._processes = processes
        self._path = path
        self._every_s = every_s
        self._step = step
        self._stopped = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="memory-sampler", daemon=True)

    def start(self) -> ResidentMemorySampler:
        """Begin sampling (one sample immediately)."""
        self._thread.start()
        return self

    def stop(self) -> None:
        """Take a last sample and stop."""
        self._stopped.set()
        self._thread.join(timeout=10)

    def _loop(self) -> None:
        started = time.monotonic()
        with self._path.open("w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(FIELDS)
            while True:
                wall = round(time.monotonic() - started, 2)
                step = self._step()
                for name, process in list(self._processes.items()):
                    if process.poll() is None and (rss := rss_mib(process.pid)) is not None:
                        writer.writerow((wall, step, name, round(rss, 2)))
                handle.flush()
                if self._stopped.wait(self._every_s):
                    return


def read(path: Path) -> list[dict[str, float | int | str]]:
    """Rows of a memory.csv, typed."""
    with path.open() as handle:
        return [{"wall_s": float(r["wall_s"]), "step": int(r["step"]), "process": r["process"],
                 "rss_mib": float(r["rss_mib"])} for r in csv.DictReader(handle)]


def growth(rows: list[dict[str, float | int | str]], warmup_fraction: float = 0.2) -> dict[str, dict[str, float]]:
    """Per process: RSS after warm-up, at the end, the peak, and the growth rate in MiB per
    1,000 steps (least squares over the post-warm-up samples)."""
    import numpy as np

    out: dict[str, dict[str, float]] = {}
    for name in sorted({str(r["process"]) for r in rows}):
        mine = [r for r in rows if r["process"] == name]
        steps = np.array([float(r["step"]) for r in mine])
        rss = np.array([float(r["rss_mib"]) for r in mine])
        if len(mine) < 3 or steps.max() <= 0:
            continue
        keep = steps >= warmup_fraction * steps.max()
        if keep.sum() < 2 or np.ptp(steps[keep]) == 0:
            continue
        slope = float(np.polyfit(steps[keep], rss[keep], 1)[0]) * 1000.0
        out[name] = {"after_warmup_mib": round(float(rss[keep][0]), 1), "end_mib": round(float(rss[-1]), 1),
                     "peak_mib": round(float(rss.max()), 1), "mib_per_1000_steps": round(slope, 3)}
    return out
