"""How robots move, compiled: each searcher's next goal, what the proximity sensors feel,
differential-drive steering toward the goal, rigid contacts, and the odometer."""
from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from aita_allocators.core.random import Stream, uniform_at
from aita_sim.world import draws
from aita_sim.world.arena import DUMP, FORAGE
from aita_sim.world.cells import close_pairs
from aita_sim.world.geometry import Box, area_at, clamp, point_in
from aita_sim.world.resources import DROP_AREA, SEARCH_AREA

WORLD_STREAM = int(Stream.WORLD)
WAYPOINT, REDRAW_DROP_POINT, RANDOM_WALK = draws.WAYPOINT, draws.REDRAW_DROP_POINT, draws.RANDOM_WALK
FORAGING = 0  # the task index of foraging
# How far ahead a random walker's goal sits (it only sets the direction).
WALK_LOOKAHEAD_M = 0.5


class GoalParams(NamedTuple):
    """How goals are chosen (from ``robot`` in the config)."""

    radius: float  # the robot's radius: goals keep two radii from area edges
    reached_m: float  # a goal this close is reached
    timeout: int  # steps after which an unreached goal is drawn again
    memory_steps: int  # steps a forager returns to its last find (0: never)
    memory_radius: float  # half side of the square around the last find
    max_speed: float  # m/s
    random_walk: bool  # foragers search by a random walk (robot.search)
    walk_speed: float  # m/s
    walk_turn: float  # largest heading change per step (radians)
    marker: bool  # carriers steer to the drop area's centre (robot.drop_point: marker)


@nb.njit(cache=True)
def choose_goals(k: int, seed_key: np.uint64, goals: GoalParams, box: Box, live: np.ndarray, carrying: np.ndarray,
                 go_home: np.ndarray, changed: np.ndarray, activity: np.ndarray, pos: np.ndarray, heading: np.ndarray,
                 waypoint: np.ndarray, waypoint_step: np.ndarray, carried_stage: np.ndarray,
                 forage_point: np.ndarray, forage_step: np.ndarray, dwell_kind: np.ndarray, returning: np.ndarray,
                 stop: np.ndarray, speed: np.ndarray) -> None:
    """Waypoints: a searcher draws a new one in its task's area when it reached the old one,
    waited too long, changed activity or the old one lies in the wrong area; a carrier whose
    drop point is unreachable for long gets a new one; a random-walking forager turns a little
    (after driving back to its last pick-up point, when it returns there). Fills ``stop`` (idle
    at home, holding or waiting with a resource, or not live) and ``speed`` (m/s)."""
    radius, reached_m, timeout = goals.radius, goals.reached_m, goals.timeout
    memory_steps, memory_radius = goals.memory_steps, goals.memory_radius
    half_w, half_h, areas = box.half_w, box.half_h, box.areas
    lo = 2 * radius
    for i in range(pos.shape[0]):
        speed[i] = goals.max_speed
        if dwell_kind[i] != 0:
            stop[i] = True  # holding a resource where it was picked, or waiting to drop it
            continue
        carries = carrying[i] >= 0
        stale = k - waypoint_step[i] >= timeout
        if live[i] and carries and stale:
            u0, u1 = 0.5, 0.5
            if not goals.marker:
                u0 = uniform_at(seed_key, WORLD_STREAM, i, k, 0, REDRAW_DROP_POINT)
                u1 = uniform_at(seed_key, WORLD_STREAM, i, k, 1, REDRAW_DROP_POINT)
            x, y = point_in(DROP_AREA[carried_stage[i]], u0, u1, 2 * radius, box)
            waypoint[i, 0], waypoint[i, 1], waypoint_step[i] = x, y, k
        region = SEARCH_AREA[activity[i]] if activity[i] >= 0 else DUMP
        if go_home[i] and not carries:
            region = DUMP
        searching_raw = live[i] and not carries and activity[i] == FORAGING and region == FORAGE
        if changed[i] or not searching_raw:
            returning[i] = False
        if returning[i]:
            # Back to the last pick-up point at full speed; from there it searches again.
            dx, dy = forage_point[i, 0] - pos[i, 0], forage_point[i, 1] - pos[i, 1]
            if np.sqrt(dx * dx + dy * dy) < reached_m:
                returning[i] = False
            else:
                waypoint[i, 0], waypoint[i, 1], waypoint_step[i] = forage_point[i, 0], forage_point[i, 1], k
                stop[i] = False
                continue
        if goals.random_walk and searching_raw:
            turn = (2 * uniform_at(seed_key, WORLD_STREAM, i, k, 0, RANDOM_WALK) - 1) * goals.walk_turn
            direction = heading[i] + turn
            x = min(max(pos[i, 0] + WALK_LOOKAHEAD_M * np.cos(direction), -half_w + lo), half_w - lo)
            y = min(max(pos[i, 1] + WALK_LOOKAHEAD_M * np.sin(direction), -half_h + lo), half_h - lo)
            waypoint[i, 0], waypoint[i, 1], waypoint_step[i] = x, y, k
            speed[i] = goals.walk_speed
            stop[i] = False
            continue
        dx, dy = waypoint[i, 0] - pos[i, 0], waypoint[i, 1] - pos[i, 1]
        reached = np.sqrt(dx * dx + dy * dy) < reached_m
        wrong = region != FORAGE and area_at(waypoint[i, 0], waypoint[i, 1], areas) != region
        if live[i] and not carries and (reached or stale or changed[i] or wrong):
            u0 = uniform_at(seed_key, WORLD_STREAM, i, k, 0, WAYPOINT)
            u1 = uniform_at(seed_key, WORLD_STREAM, i, k, 1, WAYPOINT)
            if region == FORAGE and memory_steps > 0 and forage_step[i] >= 0 and k - forage_step[i] <= memory_steps:
                # Back to where the last raw resource was found: a point in the square around it.
                lo = 2 * radius
                x = min(max(forage_point[i, 0] + (2 * u0 - 1) * memory_radius, -half_w + lo), half_w - lo)
                y = min(max(forage_point[i, 1] + (2 * u1 - 1) * memory_radius, -half_h + lo), half_h - lo)
            else:
                x, y = point_in(region, u0, u1, 2 * radius, box)
            waypoint[i, 0], waypoint[i, 1], waypoint_step[i] = x, y, k
        idle_home = activity[i] < 0 and not carries and area_at(pos[i, 0], pos[i, 1], areas) == DUMP
        stop[i] = (not live[i]) or idle_home


@nb.njit(cache=True)
def repulsion(pos: np.ndarray, active: np.ndarray, live: np.ndarray, radius: float, sensor_range: float,
              box: Box) -> np.ndarray:
    """What the proximity sensors feel: a push away from robots and walls within range."""
    n = pos.shape[0]
    half_w, half_h = box.half_w, box.half_h
    push = np.zeros((n, 2))
    i, j, d = close_pairs(pos, np.flatnonzero(active), sensor_range + 2 * radius, half_w, half_h)
    for p in range(i.shape[0]):
        a, b = i[p], j[p]
        weight = min(max(1.0 - (d[p] - 2 * radius) / sensor_range, 0.0), 1.0) / max(d[p], 1e-9)
        vx, vy = (pos[a, 0] - pos[b, 0]) * weight, (pos[a, 1] - pos[b, 1]) * weight
        push[a, 0] += vx
        push[a, 1] += vy
        push[b, 0] -= vx
        push[b, 1] -= vy
    wall = sensor_range + radius
    for a in range(n):
        if not live[a]:
            push[a, 0] = push[a, 1] = 0.0
            continue
        push[a, 0] += min(max(1 - (pos[a, 0] + half_w) / wall, 0.0), 1.0)
        push[a, 0] -= min(max(1 - (half_w - pos[a, 0]) / wall, 0.0), 1.0)
        push[a, 1] += min(max(1 - (pos[a, 1] + half_h) / wall, 0.0), 1.0)
        push[a, 1] -= min(max(1 - (half_h - pos[a, 1]) / wall, 0.0), 1.0)
    return push


@nb.njit(cache=True)
def drive(goal: np.ndarray, stop: np.ndarray, push: np.ndarray, pos: np.ndarray, heading: np.ndarray,
          avoid_gain: float, turn_gain: float, speed: np.ndarray, wheel_base: float, dt: float) -> None:
    """Steer each differential-drive Thymio toward its goal (plus the avoidance push), wheel
    speeds limited to the robot's top speed of this step, and integrate one ``dt``."""
    for i in range(pos.shape[0]):
        max_speed = speed[i]
        omega_max = 2 * max_speed / wheel_base
        tx, ty = goal[i, 0] - pos[i, 0], goal[i, 1] - pos[i, 1]
        norm = np.sqrt(tx * tx + ty * ty)
        if norm > 1e-9:
            tx, ty = tx / norm, ty / norm
        else:
            tx, ty = 0.0, 0.0
        tx += avoid_gain * push[i, 0]
        ty += avoid_gain * push[i, 1]
        error = (np.arctan2(ty, tx) - heading[i] + np.pi) % (2 * np.pi) - np.pi
        omega = min(max(turn_gain * error, -omega_max), omega_max)
        v = max_speed * min(max(np.cos(error), 0.0), 1.0)
        left, right = v - omega * wheel_base / 2, v + omega * wheel_base / 2
        scale = max(1.0, max(abs(left), abs(right)) / max_speed)
        left, right = left / scale, right / scale
        if stop[i]:
            v, omega = 0.0, 0.0
        else:
            v, omega = (left + right) / 2, (right - left) / wheel_base
        heading[i] = (heading[i] + omega * dt + np.pi) % (2 * np.pi) - np.pi
        pos[i, 0] += v * dt * np.cos(heading[i])
        pos[i, 1] += v * dt * np.sin(heading[i])


@nb.njit(cache=True)
def contacts(pos: np.ndarray, active: np.ndarray, radius: float, passes: int, box: Box) -> None:
    """Robots are rigid discs in a closed box: push overlapping pairs apart (all pairs of a
    pass at once), clamp to the walls, repeat."""
    members = np.flatnonzero(active)
    shift = np.zeros((pos.shape[0], 2))
    for _ in range(passes):
        i, j, d = close_pairs(pos, members, 2 * radius, box.half_w, box.half_h)
        if i.shape[0] == 0:
            break
        shift[:] = 0.0
        for p in range(i.shape[0]):
            a, b = i[p], j[p]
            if d[p] > 1e-12:
                nx, ny = (pos[a, 0] - pos[b, 0]) / d[p], (pos[a, 1] - pos[b, 1]) / d[p]
            else:
                nx, ny = 1.0, 0.0
            amount = (2 * radius - d[p]) / 2 + 1e-6
            shift[a, 0] += nx * amount
            shift[a, 1] += ny * amount
            shift[b, 0] -= nx * amount
            shift[b, 1] -= ny * amount
        for a in members:
            pos[a, 0] += shift[a, 0]
            pos[a, 1] += shift[a, 1]
        clamp(pos, radius, box)
    clamp(pos, radius, box)


@nb.njit(cache=True)
def travelled(old: np.ndarray, pos: np.ndarray, live: np.ndarray, distance: np.ndarray) -> None:
    """Add each live robot's displacement to its odometer."""
    for i in range(pos.shape[0]):
        if live[i]:
            dx, dy = pos[i, 0] - old[i, 0], pos[i, 1] - old[i, 1]
            distance[i] += np.sqrt(dx * dx + dy * dy)
