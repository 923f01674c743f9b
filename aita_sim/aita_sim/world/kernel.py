"""The world's whole step as one compiled call: the robots' decisions taken in, activity and
labels counted, goals chosen, the Thymios steered, integrated and kept apart, resources
dropped, picked and carried. One call instead of a dozen numpy operations and nine kernel
calls a step, which at 40 robots cost more than the physics itself."""
from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from aita_allocators.core.vocabulary import FIRST_WORKING_STATE, NO_TASK
from aita_sim.world import navigation, resources
from aita_sim.world.geometry import Box
from aita_sim.world.navigation import GoalParams


class StepParams(NamedTuple):
    """What a step needs besides the state, fixed for a run (from ``robot``, ``stages`` and ``dt``)."""

    goals: GoalParams
    box: Box
    radius: float
    sensor_range: float
    avoidance: bool
    avoid_gain: float
    turn_gain: float
    wheel_base: float
    dt: float
    contact_passes: int
    pickup_radius: float
    return_to_pickup: bool
    drop_wait: np.ndarray  # int64 [N_TASKS, 2]: per stage, the drop wait's [low, high] steps
    pick_hold: np.ndarray  # int64 [N_TASKS]: per stage, the steps a picked resource is held


class PackedParams(NamedTuple):
    """:class:`StepParams` as five arrays: what the compiled step is called with. Numba
    takes a nested tuple apart field by field on every call (~6 us a step at 40 robots, a
    sixth of the world's step); arrays cost it a pointer each."""

    reals: np.ndarray  # float64
    whole: np.ndarray  # int64 (counts, steps and flags)
    areas: np.ndarray
    drop_wait: np.ndarray
    pick_hold: np.ndarray


def pack(p: StepParams) -> PackedParams:
    """The arrays :func:`step` unpacks back into ``p``."""
    g = p.goals
    reals = np.array([g.radius, g.reached_m, g.memory_radius, g.max_speed, g.walk_speed, g.walk_turn, p.box.half_w,
                      p.box.half_h, p.radius, p.sensor_range, p.avoid_gain, p.turn_gain, p.wheel_base, p.dt,
                      p.pickup_radius], np.float64)
    whole = np.array([g.timeout, g.memory_steps, g.random_walk, g.marker, p.avoidance, p.contact_passes,
                      p.return_to_pickup], np.int64)
    return PackedParams(reals, whole, np.ascontiguousarray(p.box.areas, np.float64),
                        np.ascontiguousarray(p.drop_wait, np.int64), np.ascontiguousarray(p.pick_hold, np.int64))


@nb.njit(cache=True)
def unpack(reals: np.ndarray, whole: np.ndarray, areas: np.ndarray, drop_wait: np.ndarray,
           pick_hold: np.ndarray) -> StepParams:
    """The :class:`StepParams` that :func:`pack` packed."""
    goals = GoalParams(reals[0], reals[1], whole[0], whole[1], reals[2], reals[3], whole[2] != 0, reals[4], reals[5],
                       whole[3] != 0)
    return StepParams(goals, Box(reals[6], reals[7], areas), reals[8], reals[9], whole[4] != 0, reals[10], reals[11],
                      reals[12], reals[13], whole[5], reals[14], whole[6] != 0, drop_wait, pick_hold)


@nb.njit(cache=True)
def tally(active: np.ndarray, failed: np.ndarray, task: np.ndarray, state: np.ndarray, work: np.ndarray,
          res_stage: np.ndarray, processed_stage: int) -> tuple[np.ndarray, int, np.ndarray]:
    """What a step records of the world, in one pass: robots in the arena working on each task
    (the true supply), resources fully processed, the swarm's cumulative work per task (as
    numpy's bincount / count_nonzero / sum give them, ~20 us in all at 40 robots; this ~1)."""
    supply = np.zeros(3, np.int64)
    total = np.zeros(3, np.int64)
    for i in range(task.shape[0]):
        if active[i] and not failed[i] and state[i] >= FIRST_WORKING_STATE and 0 <= task[i] < 3:
            supply[task[i]] += 1
        for t in range(3):
            total[t] += work[i, t]
    processed = 0
    for j in range(res_stage.shape[0]):
        if res_stage[j] == processed_stage:
            processed += 1
    return supply, processed, total


@nb.njit(cache=True)
def decide(task: np.ndarray, state: np.ndarray, live: np.ndarray, s_task: np.ndarray, s_state: np.ndarray,
           carrying: np.ndarray, activity: np.ndarray, activity_changes: np.ndarray, label: np.ndarray,
           task_changes: np.ndarray, changed: np.ndarray) -> None:
    """Take in the live robots' decisions; a robot works its task while it works (a carrier
    goes on with what it carries) and idles otherwise. Counts changes of activity (``changed``
    says whose) and the thesis' task switches: a new label, not the first one; a resting robot
    keeps its label."""
    for i in range(task.shape[0]):
        if live[i]:
            s_task[i], s_state[i] = task[i], state[i]
        if carrying[i] < 0:
            now = s_task[i] if s_state[i] >= FIRST_WORKING_STATE and s_task[i] >= 0 else NO_TASK
        else:
            now = activity[i]
        changed[i] = live[i] and now != activity[i]
        if changed[i]:
            activity_changes[i] += 1
        activity[i] = now
        if live[i] and now >= 0 and now != label[i]:
            if label[i] >= 0:
                task_changes[i] += 1
            label[i] = now


@nb.njit(cache=True)
def step(k: int, seed_key: np.uint64, reals: np.ndarray, whole: np.ndarray, areas: np.ndarray,
         drop_wait: np.ndarray, pick_hold: np.ndarray, task: np.ndarray, state: np.ndarray, go_home: np.ndarray,
         pos: np.ndarray, heading: np.ndarray, waypoint: np.ndarray, waypoint_step: np.ndarray,
         activity: np.ndarray, s_task: np.ndarray, s_state: np.ndarray, carrying: np.ndarray, work: np.ndarray,
         distance: np.ndarray, activity_changes: np.ndarray, label: np.ndarray, task_changes: np.ndarray,
         active: np.ndarray, failed: np.ndarray, leaving: np.ndarray, forage_point: np.ndarray,
         forage_step: np.ndarray, dwell_kind: np.ndarray, dwell_until: np.ndarray, returning: np.ndarray,
         res_pos: np.ndarray, res_stage: np.ndarray, res_carrier: np.ndarray, free_head: np.ndarray,
         free_next: np.ndarray, free_prev: np.ndarray, free_cell: np.ndarray, free_grid: np.ndarray) -> None:
    """Execute step ``k`` of every robot's decision (``task``, ``state``, ``go_home``) in place
    (the parameters as :func:`pack` packs them)."""
    p = unpack(reals, whole, areas, drop_wait, pick_hold)
    n = pos.shape[0]
    live = np.empty(n, np.bool_)
    for i in range(n):
        if leaving[i] and carrying[i] < 0:
            active[i] = False  # a leaving robot goes once it has dropped its load
        live[i] = active[i] and not failed[i]
    changed = np.empty(n, np.bool_)
    decide(task, state, live, s_task, s_state, carrying, activity, activity_changes, label, task_changes, changed)
    resources.release(k, dwell_kind, dwell_until, waypoint_step)
    carried_stage = np.zeros(n, np.int64)
    for i in range(n):
        if carrying[i] >= 0:
            carried_stage[i] = res_stage[carrying[i]]
    stop = np.empty(n, np.bool_)
    speed = np.empty(n)
    navigation.choose_goals(k, seed_key, p.goals, p.box, live, carrying, go_home, changed, activity, pos, heading,
                            waypoint, waypoint_step, carried_stage, forage_point, forage_step, dwell_kind, returning,
                            stop, speed)
    old = pos.copy()
    if p.avoidance:
        push = navigation.repulsion(pos, active, live, p.radius, p.sensor_range, p.box)
        gain = p.avoid_gain
    else:
        push = np.zeros_like(pos)
        gain = 0.0
    navigation.drive(waypoint, stop, push, pos, heading, gain, p.turn_gain, speed, p.wheel_base, p.dt)
    navigation.contacts(pos, active, p.radius, p.contact_passes, p.box)
    navigation.travelled(old, pos, live, distance)
    marker = p.goals.marker
    resources.drop(k, seed_key, live, carrying, pos, waypoint, work, res_pos, res_stage, res_carrier,
                   p.goals.reached_m, p.box.areas, marker, p.drop_wait, dwell_kind, dwell_until, p.return_to_pickup,
                   forage_step, returning, 2 * p.radius, free_head, free_next, free_prev, free_cell, free_grid)
    resources.pick(k, seed_key, p.box, p.pickup_radius, p.radius, live, carrying, activity, leaving, pos, waypoint,
                   waypoint_step, res_pos, res_stage, res_carrier, forage_point, forage_step, marker, p.pick_hold,
                   dwell_kind, dwell_until, free_head, free_next, free_prev, free_cell, free_grid)
    resources.carry(pos, res_pos, carrying)
