"""The progress bar of a run, the same for both engines: toward the target of processed
resources when the run has one (so its estimate is of the run's real end), else toward the
step cap."""
from __future__ import annotations

from typing import Any

from aita_sim.config import Experiment


class RunProgress:
    """A tqdm bar fed with (step, processed) as the run goes."""

    def __init__(self, exp: Experiment, desc: str, enabled: bool = True) -> None:
        from tqdm import tqdm

        self.target = exp.run.target_processed
        total, unit = (self.target, "resource") if self.target is not None else (exp.run.max_steps, "step")
        self.bar: Any = tqdm(total=total, unit=unit, desc=desc, disable=not enabled, smoothing=0.1)

    def update(self, step: int, processed: int) -> None:
        """The run reached ``step`` with ``processed`` resources processed."""
        done = min(processed, self.target) if self.target is not None else step
        self.bar.update(done - self.bar.n)
        if self.target is not None:
            self.bar.set_postfix(step=step, refresh=False)
        else:
            self.bar.set_postfix(processed=processed, refresh=False)

    def close(self) -> None:
        """Finish the bar."""
        self.bar.close()
