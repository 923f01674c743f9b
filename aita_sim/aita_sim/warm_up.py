"""The radio's and the nest's compiled kernels made ready before a run's lock step starts
(why: :mod:`aita_allocators.warm_up`): throwaway copies stepped once through their paths."""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from aita_allocators.algorithms import create_information_centre, uses_nest
from aita_allocators.algorithms.information_centre import Reports
from aita_allocators.core.interface import Context
from aita_allocators.core.random import CounterRandom
from aita_allocators.core.vocabulary import N_TASKS, NO_TASK
from aita_sim.config import Experiment
from aita_sim.nest import exchange
from aita_sim.radio import Medium


def radio(exp: Experiment) -> None:
    """A step of broadcasts through a throwaway medium: two senders, everyone listening."""
    n = exp.run.robots
    medium = Medium(exp.radio, CounterRandom(exp.run.seed))
    medium.broadcast(0, np.arange(min(2, n), dtype=np.int64), np.zeros((n, 2)), np.ones(n, bool))


def nest(exp: Experiment) -> None:
    """Three steps of one robot's reports (idle, working, carrying) through a throwaway
    information centre and medium, then reports lost on their way (all of a step's, and some:
    the exchange's other paths) (allocators with a nest side; nothing otherwise)."""
    if not uses_nest(exp.run.allocator):
        return
    rng = CounterRandom(exp.run.seed)
    context = Context(roster=exp.run.robots, demand=exp.demand, gone_after=exp.run.gone_after, rng=rng)
    centre = create_information_centre(exp.run.allocator, exp.allocator_params, context)
    medium = Medium(exp.radio, rng)
    for step in range(3):
        exchange(centre, medium, Reports(
            step=step, robot_ids=np.zeros(1, np.int64), task=np.array([NO_TASK + step], np.int8),
            state=np.array([step % 2], np.int8), potential=np.full((1, N_TASKS), step, np.int16),
            work=np.full((1, N_TASKS), step, np.uint32), carrying=np.array([step == 2])))
    # A step's reports all lost, then some lost and some not: whichever way the run's own
    # radio draws, the lock step meets no path compiled for the first time.
    every = np.array([0, min(1, exp.run.robots - 1)], np.int64)
    batch = Reports(step=3, robot_ids=every, task=np.zeros(2, np.int8), state=np.zeros(2, np.int8),
                    potential=np.zeros((2, N_TASKS), np.int16), work=np.zeros((2, N_TASKS), np.uint32),
                    carrying=np.zeros(2, np.bool_))
    exchange(centre, Medium(replace(exp.radio, p_noise=1.0), rng), batch)
    halves = Medium(replace(exp.radio, p_noise=0.5), CounterRandom(0))
    for step in range(4, 100):
        legs = exchange(centre, halves, replace(batch, step=step))
        if legs.reached.any() and not legs.reached.all():
            break
