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

import numpy as np

from aita_allocators.core.random import CounterRandom, Stream
from aita_allocators.core.vocabulary import N_TASKS, NO_TASK, TASK_NAMES, is_working
from aita_sim.world.arena import DUMP, FORAGE, TRANSIT, WASTE, Arena
from aita_sim.world.params import WorldParams
from aita_sim.world.spatial import GridIndex, close_pairs

# Resource stages, as in aita_msgs/WorldSnapshot.
RAW, DUMPED, IN_TRANSIT, PROCESSED = 0, 1, 2, 3
# Per task: the stage it picks, the area it searches, the area it drops in.
PICK_STAGE = np.array([RAW, DUMPED, IN_TRANSIT])
SEARCH_AREA = np.array([FORAGE, DUMP, TRANSIT])
DROP_AREA = np.array([DUMP, TRANSIT, WASTE])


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
    switches: np.ndarray  # int64 [N]: changes of activity
    active: np.ndarray  # bool [N]: in the arena (not removed)
    failed: np.ndarray  # bool [N]: broken down (stands still, never answers)
    leaving: np.ndarray  # bool [N]: removed as soon as it has dropped its load
    res_pos: np.ndarray  # [M, 2]
    res_stage: np.ndarray  # uint8 [M]
    res_carrier: np.ndarray  # int64 [M]: robot carrying it, or -1


class World:
    """The world model. Construct, then call :meth:`step` with each step's decisions."""

    def __init__(self, params: WorldParams, robots: int, rng: CounterRandom) -> None:
        self.params = params
        self.robots = robots
        self.rng = rng
        self.arena = Arena.from_params(params.arena)
        self.state = self._initial_state()

    def _uniform(self, ids: np.ndarray, step: int, count: int, salt: int) -> np.ndarray:
        return self.rng.uniform(Stream.WORLD, ids, step, count, other=salt)

    def _initial_state(self) -> WorldState:
        n, m = self.robots, self.params.arena.resources
        ids = np.arange(n)
        pos = self._place_robots(ids)
        heading = (self._uniform(ids, 0, 1, salt=1)[:, 0] * 2 - 1) * np.pi
        return WorldState(
            step=0, pos=pos, heading=heading, waypoint=pos.copy(), waypoint_step=np.full(n, -(10**9)),
            activity=np.full(n, NO_TASK, np.int8), task=np.full(n, NO_TASK, np.int8),
            state=np.zeros(n, np.int8), carrying=np.full(n, -1, np.int64), work=np.zeros((n, N_TASKS), np.uint32),
            distance=np.zeros(n), switches=np.zeros(n, np.int64), active=np.ones(n, bool),
            failed=np.zeros(n, bool), leaving=np.zeros(n, bool),
            res_pos=self._place_resources(m), res_stage=np.full(m, RAW, np.uint8),
            res_carrier=np.full(m, -1, np.int64))

    def _place_robots(self, ids: np.ndarray) -> np.ndarray:
        """Non-overlapping random start positions anywhere in the box (keyed draws, with
        redraws for the robots that would overlap)."""
        r = self.params.robot.radius
        pos = np.zeros((ids.size, 2))
        todo = ids.copy()
        for attempt in range(1000):
            u = self._uniform(todo, 0, 2, salt=100 + attempt)
            pos[todo] = self.arena.point_in(np.full(todo.size, FORAGE), u, margin=2 * r)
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
            u = self.rng.uniform(Stream.WORLD, todo, 0, 2, other=10_000 + attempt)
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
        return self.arena.area_of(self.state.pos)

    def processed(self) -> int:
        """Resources fully processed so far."""
        return int(np.count_nonzero(self.state.res_stage == PROCESSED))

    def supply(self) -> np.ndarray:
        """Robots in the arena working on each task (the true w)."""
        s = self.state
        working = self.live & is_working(s.state) & (s.task >= 0)
        return np.bincount(s.task[working], minlength=N_TASKS)[:N_TASKS]

    def total_work(self) -> np.ndarray:
        """Cumulative drops per task by the whole swarm."""
        return self.state.work.sum(axis=0, dtype=np.int64)

    # ----------------------------------------------------------------------------- stepping

    def step(self, task: np.ndarray, state: np.ndarray, go_home: np.ndarray) -> None:
        """Execute one step of every robot's decision; advances ``state.step`` by one."""
        s, p = self.state, self.params
        k = s.step
        self._workforce(k)
        live = self.live
        s.task = np.where(live, task, s.task).astype(np.int8)
        s.state = np.where(live, state, s.state).astype(np.int8)
        carrying = s.carrying >= 0
        working = is_working(s.state) & (s.task >= 0)
        activity = np.where(carrying, s.activity, np.where(working, s.task, NO_TASK)).astype(np.int8)
        changed = live & (activity != s.activity)
        s.switches += changed
        s.activity = activity

        goal, stop = self._goals(k, live, carrying, go_home, changed)
        old = s.pos.copy()
        self._drive(goal, stop, live)
        self._contacts()
        moved = np.sqrt(((s.pos - old) ** 2).sum(axis=1))
        s.distance += np.where(live, moved, 0.0)
        self._drop(live)
        self._pick(live)
        held = s.res_carrier >= 0
        s.res_pos[held] = s.pos[s.res_carrier[held]]
        s.step = k + 1

    def _workforce(self, k: int) -> None:
        s, w, f = self.state, self.params.workforce, self.params.faults
        if w.remove_at is not None and k == w.remove_at:
            if w.remove_task is not None:
                chosen = s.active & (s.activity == TASK_NAMES.index(w.remove_task))
            else:
                chosen = np.zeros(self.robots, bool)
                chosen[np.flatnonzero(s.active)[: w.remove_count]] = True
            s.leaving |= chosen
        gone = s.leaving & (s.carrying < 0) & s.active
        s.active[gone] = False
        if w.return_at is not None and k == w.return_at:
            back = s.leaving.copy()
            s.leaving[:] = False
            s.active[back] = True
            ids = np.flatnonzero(back)
            u = self._uniform(ids, k, 2, salt=3)
            s.pos[ids] = self.arena.point_in(np.full(ids.size, DUMP), u, margin=self.params.robot.radius)
            s.waypoint_step[ids] = -(10**9)
        if f.fail_at is not None and k == f.fail_at and f.fail_robots:
            s.failed[np.asarray(f.fail_robots, np.int64)] = True

    def _goals(self, k: int, live: np.ndarray, carrying: np.ndarray, go_home: np.ndarray,
               changed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s, p = self.state, self.params.robot
        region = np.where(s.activity >= 0, SEARCH_AREA[np.clip(s.activity, 0, None)], DUMP)
        region = np.where(go_home & ~carrying, DUMP, region)
        reached = np.sqrt(((s.waypoint - s.pos) ** 2).sum(axis=1)) < p.waypoint_reached
        stale = k - s.waypoint_step >= p.waypoint_timeout
        wrong = self.arena.area_of(s.waypoint) != region
        wrong &= region != FORAGE  # forage waypoints may fall anywhere
        redraw = live & ~carrying & (reached | stale | changed | wrong)
        # A carrier whose drop point is unreachable for long gets a new one in the same area.
        held = np.flatnonzero(live & carrying & stale)
        if held.size:
            u = self._uniform(held, k, 2, salt=5)
            area = DROP_AREA[s.res_stage[s.carrying[held]]]
            s.waypoint[held] = self.arena.point_in(area, u, margin=2 * p.radius)
            s.waypoint_step[held] = k
        ids = np.flatnonzero(redraw)
        if ids.size:
            u = self._uniform(ids, k, 2, salt=2)
            s.waypoint[ids] = self.arena.point_in(region[ids], u, margin=2 * p.radius)
            s.waypoint_step[ids] = k
        # Carriers head for the drop point drawn when they picked up (see _pick).
        goal = s.waypoint.copy()
        idle_home = (s.activity < 0) & ~carrying & (self.arena.area_of(s.pos) == DUMP)
        stop = ~live | idle_home
        return goal, stop

    def _drive(self, goal: np.ndarray, stop: np.ndarray, live: np.ndarray) -> None:
        s, p, dt = self.state, self.params.robot, self.params.dt
        to_goal = goal - s.pos
        norm = np.sqrt((to_goal ** 2).sum(axis=1))[:, None]
        direction = np.where(norm > 1e-9, to_goal / np.maximum(norm, 1e-9), 0.0)
        if p.avoidance:
            direction = direction + p.avoid_gain * self._repulsion(live)
        desired = np.arctan2(direction[:, 1], direction[:, 0])
        error = (desired - s.heading + np.pi) % (2 * np.pi) - np.pi
        omega_max = 2 * p.max_speed / p.wheel_base
        omega = np.clip(p.turn_gain * error, -omega_max, omega_max)
        v = p.max_speed * np.clip(np.cos(error), 0.0, 1.0)
        # Wheel speeds of the differential drive, limited to the Thymio's top speed.
        left, right = v - omega * p.wheel_base / 2, v + omega * p.wheel_base / 2
        scale = np.maximum(1.0, np.maximum(np.abs(left), np.abs(right)) / p.max_speed)
        left, right = left / scale, right / scale
        v = np.where(stop, 0.0, (left + right) / 2)
        omega = np.where(stop, 0.0, (right - left) / p.wheel_base)
        s.heading = (s.heading + omega * dt + np.pi) % (2 * np.pi) - np.pi
        s.pos = s.pos + (v * dt)[:, None] * np.stack([np.cos(s.heading), np.sin(s.heading)], axis=1)

    def _repulsion(self, live: np.ndarray) -> np.ndarray:
        """What the proximity sensors feel: a push away from robots and walls within range."""
        s, p = self.state, self.params.robot
        push = np.zeros_like(s.pos)
        reach = p.sensor_range + 2 * p.radius
        ids = np.flatnonzero(s.active)
        i, j, d = close_pairs(s.pos[ids], reach)
        if i.size:
            i, j = ids[i], ids[j]
            weight = np.clip(1.0 - (d - 2 * p.radius) / p.sensor_range, 0.0, 1.0) / np.maximum(d, 1e-9)
            vec = (s.pos[i] - s.pos[j]) * weight[:, None]
            np.add.at(push, i, vec)
            np.add.at(push, j, -vec)
        wall = p.sensor_range + p.radius
        a = self.arena
        push[:, 0] += np.clip(1 - (s.pos[:, 0] + a.half_width) / wall, 0, 1)
        push[:, 0] -= np.clip(1 - (a.half_width - s.pos[:, 0]) / wall, 0, 1)
        push[:, 1] += np.clip(1 - (s.pos[:, 1] + a.half_height) / wall, 0, 1)
        push[:, 1] -= np.clip(1 - (a.half_height - s.pos[:, 1]) / wall, 0, 1)
        return np.where(live[:, None], push, 0.0)

    def _contacts(self) -> None:
        """Robots are rigid discs in a closed box: separate overlaps, clamp to the walls."""
        s, r, a = self.state, self.params.robot.radius, self.arena
        ids = np.flatnonzero(s.active)
        for _ in range(self.params.robot.contact_passes):
            pos = s.pos[ids]
            i, j, d = close_pairs(pos, 2 * r)
            if i.size == 0:
                break
            overlap = 2 * r - d
            normal = np.where(d[:, None] > 1e-12, (pos[i] - pos[j]) / np.maximum(d, 1e-12)[:, None], [1.0, 0.0])
            shift = normal * (overlap / 2 + 1e-6)[:, None]
            np.add.at(pos, i, shift)
            np.add.at(pos, j, -shift)
            s.pos[ids] = pos
            self._clamp()
        self._clamp()

    def _clamp(self) -> None:
        s, r, a = self.state, self.params.robot.radius, self.arena
        s.pos[:, 0] = np.clip(s.pos[:, 0], -a.half_width + r, a.half_width - r)
        s.pos[:, 1] = np.clip(s.pos[:, 1], -a.half_height + r, a.half_height - r)

    def _drop(self, live: np.ndarray) -> None:
        s = self.state
        holders = np.flatnonzero(live & (s.carrying >= 0))
        if holders.size == 0:
            return
        res = s.carrying[holders]
        stage = s.res_stage[res]
        # Drop at the drop point (drawn in the area at pick-up, redrawn when unreachable), so
        # resources spread over the area where the next task's robots search.
        near = np.sqrt(((s.waypoint[holders] - s.pos[holders]) ** 2).sum(axis=1)) < self.params.robot.waypoint_reached
        there = (self.arena.area_of(s.pos[holders]) == DROP_AREA[stage]) & near
        robots, res, stage = holders[there], res[there], stage[there]
        s.res_stage[res] = stage + 1
        s.res_pos[res] = s.pos[robots]
        s.res_carrier[res] = -1
        s.carrying[robots] = -1
        np.add.at(s.work, (robots, stage.astype(np.int64)), 1)

    def _pick(self, live: np.ndarray) -> None:
        s, p = self.state, self.params.robot
        seekers = np.flatnonzero(live & (s.carrying < 0) & (s.activity >= 0) & ~s.leaving)
        free = np.flatnonzero((s.res_carrier < 0) & (s.res_stage < PROCESSED))
        if seekers.size == 0 or free.size == 0:
            return
        index = GridIndex(s.res_pos[free], p.pickup_radius)
        q, idx, d = index.query(s.pos[seekers], p.pickup_radius)
        res = free[idx]
        robot = seekers[q]
        match = s.res_stage[res] == PICK_STAGE[s.activity[robot]]
        robot, res, d = robot[match], res[match], d[match]
        if robot.size == 0:
            return
        # Nearest resource per robot, then the lowest robot id per resource.
        order = np.lexsort((d, robot))
        robot, res = robot[order], res[order]
        first = np.r_[True, robot[1:] != robot[:-1]]
        robot, res = robot[first], res[first]
        order = np.lexsort((robot, res))
        robot, res = robot[order], res[order]
        first = np.r_[True, res[1:] != res[:-1]]
        robot, res = robot[first], res[first]
        s.carrying[robot] = res
        s.res_carrier[res] = robot
        u = self._uniform(robot, s.step, 2, salt=4)
        s.waypoint[robot] = self.arena.point_in(DROP_AREA[s.res_stage[res]], u, margin=2 * p.radius)
        s.waypoint_step[robot] = s.step
