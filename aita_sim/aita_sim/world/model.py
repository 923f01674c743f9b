"""The swarm world, batched: arrays over robots and over resources, stepped by plain numpy.

One :meth:`World.step` executes every robot's decision for one ``dt``: choose a goal from
the robot's task, steer a differential-drive Thymio toward it with proximity-sensor
avoidance, integrate, resolve contacts (no overlap, no escape), then pick up and drop.
Resources move raw -> dumped -> in transit -> processed, one carry at a time; each drop
adds one to the robot's work counter of its task, from which the demand follows
(:func:`aita_allocators.core.demand.demand_from_work`). Random draws are keyed by
(seed, robot, step) like the allocators', so the world is identical in both engines.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from aita_allocators.core.random import CounterRandom, Stream
from aita_allocators.core.vocabulary import N_TASKS, NO_TASK, TASK_NAMES
from aita_sim.world import draws, kernel
from aita_sim.world.arena import DUMP, FORAGE, Arena
from aita_sim.world.free_index import FreeIndex
from aita_sim.world.geometry import Box, areas_of
from aita_sim.world.kernel import StepParams, pack
from aita_sim.world.navigation import GoalParams
from aita_sim.world.params import WorldParams
from aita_sim.world.resources import DUMPED, IN_TRANSIT, PROCESSED, RAW  # noqa: F401 (the stages live here too)
from aita_sim.world.spatial import close_pairs


class Tally(NamedTuple):
    """What a recorded step takes of the world (:meth:`World.tally`)."""

    supply: np.ndarray  # int64 [3]: robots in the arena working on each task (the true w)
    processed: int  # resources fully processed so far
    total_work: np.ndarray  # int64 [3]: the swarm's cumulative drops per task


@dataclass
class WorldState:
    """Everything that changes, as arrays. Robot arrays are [N], resource arrays [M]."""

    step: int
    pos: np.ndarray  # [N, 2] metres
    heading: np.ndarray  # [N] radians
    waypoint: np.ndarray  # [N, 2]
    waypoint_step: np.ndarray  # [N] step the waypoint was drawn
    activity: np.ndarray  # int8 [N]: the task being worked, NO_TASK when idle
    task: np.ndarray  # int8 [N]: assigned task (kept by reserves), for snapshots
    state: np.ndarray  # int8 [N]: AITA state, for snapshots
    carrying: np.ndarray  # int64 [N]: resource index or -1
    work: np.ndarray  # uint32 [N, 3]: cumulative drops per task
    distance: np.ndarray  # [N] metres travelled
    activity_changes: np.ndarray  # int64 [N]: changes of activity (idle counts as one)
    label: np.ndarray  # int8 [N]: the task last worked (NO_TASK before the first); resting keeps it
    task_changes: np.ndarray  # int64 [N]: changes of that label (the thesis' task switches)
    active: np.ndarray  # bool [N]: in the arena (not removed)
    failed: np.ndarray  # bool [N]: broken down (stands still, never answers)
    leaving: np.ndarray  # bool [N]: removed as soon as it has dropped its load
    forage_point: np.ndarray  # [N, 2] where the robot last picked up a raw resource
    forage_step: np.ndarray  # int64 [N] when (-1: never)
    dwell_kind: np.ndarray  # int8 [N]: resources.MOVING, HOLDING (what it picked) or WAITING (to drop)
    dwell_until: np.ndarray  # int64 [N]: the step the hold or the wait ends
    returning: np.ndarray  # bool [N]: driving back to its last pick-up point (robot.return_to_pickup)
    res_pos: np.ndarray  # [M, 2]
    res_stage: np.ndarray  # uint8 [M]
    res_carrier: np.ndarray  # int64 [M]: robot carrying it, or -1
    free: FreeIndex  # where the free resources lie (kept up to date by the step)


class World:
    """The world model. Construct, then call :meth:`step` with each step's decisions."""

    def __init__(self, params: WorldParams, robots: int, rng: CounterRandom) -> None:
        self.params = params
        self.robots = robots
        self.rng = rng
        self.arena = Arena.from_params(params.arena)
        self._drop_wait = np.asarray(params.stages.drop_wait, np.int64).reshape(N_TASKS, 2)
        self._pick_hold = np.asarray(params.stages.pick_hold, np.int64)
        p, a = params.robot, self.arena
        box = Box(a.half_width, a.half_height, a.areas)
        goals = GoalParams(p.radius, p.waypoint_reached, p.waypoint_timeout, p.forage_memory_steps,
                           p.forage_memory_radius, p.max_speed, p.search == "random_walk", p.random_walk_speed,
                           p.random_walk_turn, p.drop_point == "marker")
        self._step_params = pack(StepParams(goals, box, p.radius, p.sensor_range, p.avoidance, p.avoid_gain,
                                            p.turn_gain, p.wheel_base, params.dt, p.contact_passes, p.pickup_radius,
                                            p.return_to_pickup, self._drop_wait, self._pick_hold))
        self.state = self._initial_state()

    def _uniform(self, ids: np.ndarray, step: int, count: int, salt: int) -> np.ndarray:
        return self.rng.uniform(Stream.WORLD, ids, step, count, other=salt)

    def _initial_state(self) -> WorldState:
        n, m = self.robots, self.params.arena.resources
        ids = np.arange(n)
        res_pos, res_stage, res_carrier = self._place_resources(m), np.full(m, RAW, np.uint8), np.full(m, -1, np.int64)
        pos = self._place_robots(ids)
        heading = (self._uniform(ids, 0, 1, salt=draws.HEADING)[:, 0] * 2 - 1) * np.pi
        return WorldState(
            step=0, pos=pos, heading=heading, waypoint=pos.copy(), waypoint_step=np.full(n, -(10**9)),
            activity=np.full(n, NO_TASK, np.int8), task=np.full(n, NO_TASK, np.int8),
            state=np.zeros(n, np.int8), carrying=np.full(n, -1, np.int64), work=np.zeros((n, N_TASKS), np.uint32),
            distance=np.zeros(n), activity_changes=np.zeros(n, np.int64), label=np.full(n, NO_TASK, np.int8),
            task_changes=np.zeros(n, np.int64), active=np.ones(n, bool),
            failed=np.zeros(n, bool), leaving=np.zeros(n, bool), forage_point=np.zeros((n, 2)),
            forage_step=np.full(n, -1, np.int64), dwell_kind=np.zeros(n, np.int8),
            dwell_until=np.zeros(n, np.int64), returning=np.zeros(n, bool),
            res_pos=res_pos, res_stage=res_stage, res_carrier=res_carrier,
            free=FreeIndex.build(res_pos, res_stage, res_carrier, PROCESSED, self.params.robot.pickup_radius,
                                 self.arena.half_width, self.arena.half_height))

    def relist_resources(self) -> None:
        """After resources were edited by hand (their stage, carrier or place), list the free
        ones again where they are (the step keeps the list itself)."""
        s = self.state
        s.free.refill(s.res_pos, s.res_stage, s.res_carrier, PROCESSED)

    def _start_square(self, count: int) -> np.ndarray | None:
        """robot.start: home: [x0, y0, x1, y1] of the dump area, grown about its centre (within
        the arena) until the swarm covers at most a third of it; None: anywhere."""
        if self.params.robot.start != "home":
            return None
        r, a = self.params.robot.radius, self.arena
        x0, y0, x1, y1 = a.areas[DUMP]
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        half = max((x1 - x0) / 2, np.sqrt(count * np.pi * (1.1 * r) ** 2 * 3) / 2 + 2 * r)
        hx, hy = min(half, a.half_width), min(half, a.half_height)
        cx = float(np.clip(cx, -a.half_width + hx, a.half_width - hx))
        cy = float(np.clip(cy, -a.half_height + hy, a.half_height - hy))
        return np.array([cx - hx, cy - hy, cx + hx, cy + hy])

    def _place_robots(self, ids: np.ndarray) -> np.ndarray:
        """Non-overlapping random start positions anywhere in the box, or at home (keyed draws,
        with redraws for the robots that would overlap)."""
        r = self.params.robot.radius
        pos = np.zeros((ids.size, 2))
        todo = ids.copy()
        square = self._start_square(ids.size)
        for attempt in range(1000):
            u = self._uniform(todo, 0, 2, salt=draws.ROBOT_PLACEMENT + attempt)
            if square is None:
                pos[todo] = self.arena.point_in(np.full(todo.size, FORAGE), u, margin=2 * r)
            else:
                x0, y0, x1, y1 = square + np.array([2 * r, 2 * r, -2 * r, -2 * r])
                pos[todo] = np.stack([x0 + u[:, 0] * (x1 - x0), y0 + u[:, 1] * (y1 - y0)], axis=1)
            i, j, _ = close_pairs(pos, 2.2 * r)
            clash = np.unique(np.maximum(i, j))
            if clash.size == 0:
                return pos
            todo = clash
        raise RuntimeError("could not place the robots without overlap: the arena is too small for them")

    def _place_resources(self, m: int) -> np.ndarray:
        """Uniform in the foraging area (outside the nest areas)."""
        pos = np.zeros((m, 2))
        todo = np.arange(m)
        for attempt in range(1000):
            if todo.size == 0:
                break
            u = self.rng.uniform(Stream.WORLD, todo, 0, 2, other=draws.RESOURCE_PLACEMENT + attempt)
            pos[todo] = self.arena.point_in(np.full(todo.size, FORAGE), u, margin=self.params.robot.radius)
            todo = todo[self.arena.area_of(pos[todo]) != FORAGE]
        return pos

    # ----------------------------------------------------------------------------- views

    @property
    def live(self) -> np.ndarray:
        """Robots in the arena and working order: they move, sense and talk."""
        return self.state.active & ~self.state.failed

    def areas(self) -> np.ndarray:
        """Area code of every robot."""
        return areas_of(self.state.pos, self.arena.areas)

    def tally(self) -> Tally:
        """The supply, the processed count and the total work now, in one compiled pass (what a
        recorded step takes of the world: ~6 us at 40 robots, ~21 as the three below)."""
        s = self.state
        supply, processed, total = kernel.tally(s.active, s.failed, s.task, s.state, s.work, s.res_stage, PROCESSED)
        return Tally(supply, int(processed), total)

    def processed(self) -> int:
        """Resources fully processed so far."""
        return int(np.count_nonzero(self.state.res_stage == PROCESSED))

    def supply(self) -> np.ndarray:
        """Robots in the arena working on each task (the true w)."""
        return self.tally().supply

    def total_work(self) -> np.ndarray:
        """Cumulative drops per task by the whole swarm."""
        return self.state.work.sum(axis=0, dtype=np.int64)

    # ----------------------------------------------------------------------------- stepping

    def step(self, task: np.ndarray, state: np.ndarray, go_home: np.ndarray) -> None:
        """Execute one step of every robot's decision; advances ``state.step`` by one."""
        s = self.state
        k = s.step
        self._workforce(k)
        kernel.step(k, self.rng.seed_key, *self._step_params, np.asarray(task), np.asarray(state),
                    np.asarray(go_home, bool), s.pos, s.heading, s.waypoint, s.waypoint_step, s.activity, s.task,
                    s.state, s.carrying, s.work, s.distance, s.activity_changes, s.label, s.task_changes, s.active,
                    s.failed, s.leaving, s.forage_point, s.forage_step, s.dwell_kind, s.dwell_until, s.returning,
                    s.res_pos, s.res_stage, s.res_carrier, s.free.head, s.free.nxt, s.free.prev, s.free.cell,
                    s.free.grid)
        s.step = k + 1

    def _workforce(self, k: int) -> None:
        s, w, f = self.state, self.params.workforce, self.params.faults
        # The scheduled events; a leaving robot goes once it has dropped its load (in the kernel).
        if w.remove_at is not None and k == w.remove_at:
            if w.remove_task is not None:
                chosen = s.active & (s.activity == TASK_NAMES.index(w.remove_task))
            else:
                chosen = np.zeros(self.robots, bool)
                chosen[np.flatnonzero(s.active)[: w.remove_count]] = True
            s.leaving |= chosen
        if w.return_at is not None and k == w.return_at:
            back = s.leaving.copy()
            s.leaving[:] = False
            s.active[back] = True
            ids = np.flatnonzero(back)
            u = self._uniform(ids, k, 2, salt=draws.RETURN_POINT)
            s.pos[ids] = self.arena.point_in(np.full(ids.size, DUMP), u, margin=self.params.robot.radius)
            s.waypoint_step[ids] = -(10**9)
        if f.fail_at is not None and k == f.fail_at and f.fail_robots:
            s.failed[np.asarray(f.fail_robots, np.int64)] = True
