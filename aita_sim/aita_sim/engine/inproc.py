"""The in-process engine: one process steps the world, the radio, the nest and a batch
allocator holding every robot. Fast, for sweeps; same objects and same results as the ROS
node set.

Order within step k (the ROS engine keeps the same order across its nodes):
sense (world at k) -> every robot decides from its sensing, the packet the radio delivered
and the nest's reply -> the radio delivers this step's broadcasts for k+1 (positions at k)
and the nest answers this step's reports for k+1 -> the world executes the decisions (k+1).
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aita_allocators.algorithms import create, create_information_centre, uses_nest
from aita_allocators.core.interface import Context, Inbox, NestReply, Observation
from aita_allocators.core.random import CounterRandom
from aita_sim.config import Experiment
from aita_sim.engine.progress import RunProgress
from aita_sim.nest import exchange, replies_by_robot, reports_where
from aita_sim.radio import Medium, RadioCounts
from aita_sim.schedule import NestEvent, Schedule
from aita_sim.world.arena import DUMP
from aita_sim.world.model import World

StepHook = Callable[[int, World], None]


@dataclass
class RunResult:
    """What a finished run tells its caller (the summary itself is computed from the bag)."""

    steps: int
    processed: int
    wall_s: float


class Simulation:
    """Everything of one run, stepped by :meth:`step`."""

    def __init__(self, exp: Experiment) -> None:
        self.exp = exp
        self.schedule = Schedule(exp)
        n = exp.run.robots
        self.rng = CounterRandom(exp.run.seed)
        self.world = World(exp.world, n, self.rng)
        self.context = Context(roster=n, demand=exp.demand, gone_after=exp.run.gone_after, rng=self.rng)
        self.allocator = create(exp.run.allocator, exp.allocator_params, self.context)
        self.information_centre = create_information_centre(exp.run.allocator, exp.allocator_params, self.context) \
            if uses_nest(exp.run.allocator) else None
        self.medium = Medium(exp.radio, self.rng)
        self.ids = np.arange(n)
        self.state = self.allocator.initial_state(self.ids)
        self.inbox = Inbox.nothing(n, n, self.allocator.data_width)
        self.reply = NestReply.nothing(n)

    def true_demand(self) -> np.ndarray:
        """The world's demand now."""
        return self.schedule.true_demand(self.world.state.step, self.world.total_work())

    def step(self, recorder: Any = None) -> RadioCounts:
        """One step of the whole system; returns the radio's counts."""
        world, s = self.world, self.world.state
        k = s.step
        live = world.live
        if recorder is not None:
            tally = world.tally()
            recorder.world(world, self.schedule.true_demand(k, tally.total_work), tally)
        obs = Observation(step=k, robot_ids=self.ids, carrying=s.carrying >= 0, in_dump=world.areas() == DUMP,
                          work_done=s.work.copy(), inbox=self.inbox, reply=self.reply, active=live)
        self.state, decision = self.allocator.step(self.state, obs)
        packets = self.allocator.packets(self.state)
        counts = RadioCounts()
        if self.allocator.broadcasts:
            talking = np.flatnonzero(live)
            delivery = self.medium.broadcast(k, talking, s.pos, live)
            # Rows of the packets by sender id; with everyone talking, the delivery's own rows.
            rows = delivery.packet if talking.shape[0] == self.ids.shape[0] else \
                np.where(delivery.packet >= 0, talking[np.maximum(delivery.packet, 0)], -1)
            self.inbox = Inbox(packet=rows, packets=packets)
            counts.add(delivery.counts)
        if recorder is not None:
            recorder.statuses(k, world, packets, decision, live)
        if self.information_centre is not None and self.schedule.nest_event(k) is NestEvent.UP:
            # The respawned nest process starts with an empty table.
            self.information_centre = create_information_centre(self.exp.run.allocator, self.exp.allocator_params,
                                                                self.context)
        if self.information_centre is not None and self.schedule.nest_reachable(k):
            counts.add(self._reports(k, decision, live, obs))
            if recorder is not None:
                view = self.information_centre.view(k)
                recorder.nest(k, view.demand, view.supply)
        elif self.information_centre is not None:
            # Nothing reaches a nest that is down, and nobody is there to count it.
            self.reply = NestReply.nothing(self.ids.shape[0])
        if recorder is not None:
            recorder.radio(k, counts)
        world.step(decision.task, decision.state, decision.go_home)
        return counts

    def _reports(self, k: int, decision: Any, live: np.ndarray, obs: Observation) -> RadioCounts:
        assert self.information_centre is not None
        reports = reports_where(k, decision.report & live, self.ids, decision.task, decision.state, decision.potential,
                                obs.work_done, obs.carrying)
        legs = exchange(self.information_centre, self.medium, reports)
        self.reply = replies_by_robot(self.ids.shape[0], reports.robot_ids, legs)
        return legs.counts

    def done(self) -> bool:
        """The experiment's end condition."""
        return self.schedule.done(self.world.state.step, self.world.processed())


def run(exp: Experiment, bag: Path | None, progress: bool = True, on_step: StepHook | None = None) -> RunResult:
    """Run to the end condition, recording into ``bag`` (a folder) unless it is None."""
    sim = Simulation(exp)
    started = time.perf_counter()
    bar = RunProgress(exp, f"{exp.run.allocator} x{exp.run.robots}", enabled=progress)
    recorder_cm: Any = None
    if bag is not None:
        from aita_sim.engine.step_recorder import StepRecorder

        recorder_cm = StepRecorder(bag, exp)
    recorder = recorder_cm.__enter__() if recorder_cm else None
    try:
        while not sim.done():
            sim.step(recorder)
            if on_step is not None:
                on_step(sim.world.state.step, sim.world)
            if sim.world.state.step % 100 == 0:
                bar.update(sim.world.state.step, sim.world.processed())
        bar.update(sim.world.state.step, sim.world.processed())
        if recorder is not None:
            recorder.world(sim.world, sim.true_demand(), sim.world.tally(), force_snapshot=True)
    finally:
        if recorder_cm is not None:
            recorder_cm.__exit__(None, None, None)
        bar.close()
    return RunResult(steps=sim.world.state.step, processed=sim.world.processed(),
                     wall_s=time.perf_counter() - started)
