"""What every figure shares: matplotlib without a display, saving, and smoothing that keeps
a curve's ends true."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["plt", "save", "smooth", "symlog_axis"]


def save(fig: Any, path: Path) -> Path:
    """Lay out, write a PNG and free the figure."""
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def smooth(values: np.ndarray, window: int) -> np.ndarray:
    """Centred moving mean over ``window`` samples that averages only the samples it has at
    the ends (padding with zeros dragged every curve down over its last half-window: the last
    50 steps of a run with a true mean of 836 were drawn near 400). NaNs are left out."""
    values = np.asarray(values, np.float64)
    if values.size == 0 or window <= 1:
        return values
    kernel = np.ones(min(window, values.size))
    known = np.isfinite(values)
    total = np.convolve(np.where(known, values, 0.0), kernel, mode="same")
    count = np.convolve(known.astype(np.float64), kernel, mode="same")
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def symlog_axis(axis: Any, label: str) -> None:
    """A symmetric-log y axis whose ticks a reader can read (1, 2, 5 per decade, plain
    numbers) and whose label says it is logarithmic."""
    from matplotlib.ticker import FuncFormatter, SymmetricalLogLocator

    axis.set_yscale("symlog", linthresh=1.0)
    axis.yaxis.set_major_locator(SymmetricalLogLocator(base=10, linthresh=1.0, subs=(1.0, 2.0, 5.0)))
    axis.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:,.0f}"))
    axis.set_ylabel(f"{label} (log scale)")
