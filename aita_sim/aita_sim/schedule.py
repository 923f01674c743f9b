"""The run's timeline, one implementation for both engines: the true demand at a step, when
the run ends, which robots the fault schedule has broken down, and when the nest goes down
and comes back. Plain functions of the step and the world's counters (no clock, no ROS).
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

from aita_allocators.core.demand import demand_from_work
from aita_sim.config import Experiment


class NestEvent(Enum):
    """A scheduled change of the nest before a step is sensed."""

    DOWN = "down"
    UP = "up"


@dataclass(frozen=True)
class Schedule:
    """When things happen in one run."""

    exp: Experiment

    def true_demand(self, step: int, total_work: np.ndarray) -> np.ndarray:
        """The world's demand per task at ``step`` from the swarm's cumulative work."""
        return demand_from_work(self.exp.demand, step, total_work)

    def done(self, step: int, processed: int) -> bool:
        """The end condition: the target of processed resources reached, or the step cap."""
        target = self.exp.run.target_processed
        return (target is not None and processed >= target) or step >= self.exp.run.max_steps

    def doomed(self) -> np.ndarray:
        """bool [N]: the robots the fault schedule breaks down (at ``faults.fail_at``)."""
        out = np.zeros(self.exp.run.robots, bool)
        if self.exp.world.faults.fail_at is not None:
            out[list(self.exp.world.faults.fail_robots)] = True
        return out

    def broken_down(self, step: int) -> np.ndarray:
        """bool [N]: the robots the fault schedule has broken down by ``step``."""
        fail_at = self.exp.world.faults.fail_at
        return self.doomed() & (fail_at is not None and step >= fail_at)

    def nest_event(self, step: int) -> NestEvent | None:
        """The nest outage's transition due before ``step`` is sensed, if any."""
        faults = self.exp.world.faults
        if step == faults.nest_down_at:
            return NestEvent.DOWN
        if step == faults.nest_up_at:
            return NestEvent.UP
        return None

    def nest_reachable(self, step: int) -> bool:
        """Whether reports of ``step`` can reach the nest."""
        return self.exp.world.faults.nest_reachable(step)
