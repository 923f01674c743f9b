"""The abstract-model figure: rounds to converge vs colony size, and deficit traces."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from aita_sim.palette import TASK_COLOURS, TASK_LABELS  # noqa: E402

RULE_STYLE = {"corrected": ("#1f77b4", "o", "corrected rule min(rho+1, 3)"),
              "paper_literal": ("#d62728", "s", "printed rule max(rho+1, 3)")}


def _trace(axis: Any, run: Any, rounds: int, title: str) -> None:
    x = np.arange(min(rounds, run.deficit.shape[0]))
    for t in range(3):
        axis.plot(x, run.deficit[: x.size, t], color=TASK_COLOURS[t], lw=1, label=TASK_LABELS[t])
    axis.axhline(0, color="grey", lw=0.8)
    axis.set_xlabel("round")
    axis.set_ylabel("deficit q = d - w (robots)")
    axis.set_title(title, fontsize=10)
    axis.legend(fontsize=8)
    axis.grid(alpha=0.3)


def plot_model(results: dict[str, dict[int, list[Any]]], model: Any, rule: str, path: Path) -> Path:
    """Left: median rounds to converge per colony size (log x), every seed as a dot; a cross
    at the top where most runs never converged. Middle and right: one run's deficit per
    task under each rule."""
    panels = 1 + len(results)
    fig, axes = plt.subplots(1, panels, figsize=(5.2 * panels, 4.4))
    left = axes[0]
    # Scale to the requested rule; slower runs of the other rule are drawn at the top edge.
    converged = [r.converged_at for runs in results[rule].values() for r in runs if r.converged_at is not None]
    top = min(2.0 * max(converged, default=model.rounds), model.rounds)
    for name, by_size in results.items():
        colour, marker, label = RULE_STYLE[name]
        sizes = sorted(by_size)
        medians = []
        for n in sizes:
            rounds = [r.converged_at for r in by_size[n]]
            done = [r for r in rounds if r is not None]
            ok = len(done) * 2 > len(rounds)
            medians.append(np.median(done) if ok else np.nan)
            left.scatter([n] * len(done), np.minimum(done, top), color=colour, alpha=0.35, s=14)
            if not ok:
                left.scatter([n], [top * 0.97], color=colour, marker="x", s=70)
        left.plot(sizes, medians, color=colour, marker=marker, label=label)
    left.set_ylim(0, top)
    left.set_xscale("log")
    left.set_xlabel("colony size |A| (robots, log scale)")
    left.set_ylabel("rounds to converge")
    left.set_title(f"Convergence vs colony size (x: most runs never\nconverged within {model.rounds} rounds)",
                   fontsize=10)
    left.legend(loc="lower right", fontsize=8)
    left.grid(alpha=0.3)

    size = sorted(results[rule])[len(results[rule]) // 2]
    ordered = [rule] + [r for r in results if r != rule]
    for axis, name in zip(axes[1:], ordered):
        run = results[name][size][0]
        span = 4 * run.converged_at if run.converged_at else 100
        _trace(axis, run, max(span, 60), f"{RULE_STYLE[name][2]}: {size} robots, seed {run.seed}")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
