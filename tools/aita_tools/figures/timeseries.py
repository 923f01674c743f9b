"""A run's time series from its bag (``aita plot RUN``): per task the robots working against
the demand, the squared error, the resources processed and the labour stack (robots idle and
per task at each recorded status step)."""
from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from aita_sim.palette import IDLE_COLOUR, TASK_COLOURS, TASK_LABELS
from aita_tools.errors import UserError
from aita_tools.figures.canvas import plt, save, smooth, symlog_axis

if TYPE_CHECKING:
    from aita_sim.analysis.summary import RunSeries


def timeseries_from_bag(bag: Path, out: Path, series: RunSeries | None = None) -> Path:
    """Draw the run's time series into ``out`` (PNG); ``series``: the bag's, already read."""
    from aita_sim.analysis.summary import BagError, read_series

    if series is None:
        try:
            series = read_series(bag)
        except BagError as error:
            raise UserError(str(error)) from None
    if series.steps.size == 0:
        raise UserError(f"{bag}: no demand/supply recorded")
    config_file = Path(bag).parent / "config.yaml"
    config = yaml.safe_load(config_file.read_text()) if config_file.is_file() else {}
    run = config.get("run", {})
    dt = float(run.get("dt", 0.1))
    t = series.steps * dt
    fig, axes = plt.subplots(5, 1, figsize=(10, 13), sharex=True,
                             gridspec_kw={"height_ratios": [1, 1, 1, 0.9, 1.1]})
    for task, axis in enumerate(axes[:3]):
        axis.plot(t, series.demand[:, task], color="black", lw=1.2, ls="--", label="demand")
        axis.plot(t, series.supply[:, task], color=TASK_COLOURS[task], lw=1, label="robots working")
        axis.set_ylabel("robots")
        axis.set_title(f"{TASK_LABELS[task]}: demand and robots working", fontsize=10, loc="left")
        axis.set_ylim(bottom=0)
    squared = ((series.demand - series.supply) ** 2).sum(axis=1)
    error_axis = axes[3]
    error_axis.plot(t, squared, color="#bbbbbb", lw=0.6, label="per step")
    error_axis.plot(t, smooth(squared, 50), color="black", lw=1.2, label="50-step mean")
    symlog_axis(error_axis, "robots²")
    error_axis.set_title("squared error: sum over tasks of (demand - robots working)²", fontsize=10, loc="left")
    processed_axis = axes[4].twinx()
    if series.labour_task.size:
        ts = series.status_steps * dt
        stack = [series.labour_task[:, 0]] + [series.labour_task[:, 1 + k] for k in range(3)]
        axes[4].stackplot(ts, *stack, colors=[IDLE_COLOUR, *TASK_COLOURS], alpha=0.55,
                          labels=["idle", *TASK_LABELS])
    axes[4].set_ylabel("robots")
    axes[4].set_xlabel("simulated time (s)")
    axes[4].set_title("labour (stacked) and resources processed", fontsize=10, loc="left")
    processed_axis.plot(t, series.processed, color="black", lw=1.4, label="processed")
    processed_axis.set_ylabel("resources processed")
    processed_axis.set_ylim(bottom=0)
    for axis in axes:
        axis.grid(alpha=0.3)
    # Legends beside the axes, never on the data.
    for axis in axes[:4]:
        axis.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    handles, labels = axes[4].get_legend_handles_labels()
    more, more_labels = processed_axis.get_legend_handles_labels()
    axes[4].legend(handles + more, labels + more_labels, fontsize=8, loc="upper left", bbox_to_anchor=(1.08, 1.0),
                   frameon=False)
    name = f"{run.get('allocator', '?')}, {run.get('robots', '?')} robots, seed {run.get('seed', '?')}"
    fig.suptitle(f"{Path(bag).parent.name}: {name}", fontsize=11)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    return save(fig, out)
