"""Resources, compiled: picking the nearest free resource of a task's stage, carrying it,
and dropping it in the next area, which moves it one stage on and counts the work. With
``stages`` set (the thesis' program), a robot holds what it picked for a while before it
carries it off, and waits at its drop point before the drop counts."""
from __future__ import annotations

import numba as nb
import numpy as np

from aita_allocators.core.random import Stream, uniform_at
from aita_sim.world import draws
from aita_sim.world.arena import DUMP, FORAGE, TRANSIT, WASTE
from aita_sim.world.free_index import cell_at, insert, remove
from aita_sim.world.geometry import Box, area_at, point_in, well_inside

# Resource stages, as in aita_msgs/WorldSnapshot. A task picks the stage equal to its index.
RAW, DUMPED, IN_TRANSIT, PROCESSED = 0, 1, 2, 3
# Per task (forage, process, clean): the area searched and the area dropped in; per stage
# of a carried resource, the area it is dropped in.
SEARCH_AREA = np.array([FORAGE, DUMP, TRANSIT], np.int64)
DROP_AREA = np.array([DUMP, TRANSIT, WASTE], np.int64)
WORLD_STREAM = int(Stream.WORLD)
DROP_POINT, DROP_WAIT = draws.DROP_POINT, draws.DROP_WAIT
# What a robot with a resource is doing besides carrying it (WorldState.dwell_kind).
MOVING, HOLDING, WAITING = 0, 1, 2


@nb.njit(cache=True)
def release(k: int, dwell_kind: np.ndarray, dwell_until: np.ndarray, waypoint_step: np.ndarray) -> None:
    """Robots whose hold of a picked resource is over carry it off from this step on."""
    for i in range(dwell_kind.shape[0]):
        if dwell_kind[i] == HOLDING and k >= dwell_until[i]:
            dwell_kind[i] = MOVING
            waypoint_step[i] = k  # the drop point's timeout counts from here


@nb.njit(cache=True)
def drop(k: int, seed_key: np.uint64, live: np.ndarray, carrying: np.ndarray, pos: np.ndarray, waypoint: np.ndarray,
         work: np.ndarray, res_pos: np.ndarray, res_stage: np.ndarray, res_carrier: np.ndarray, reached_m: float,
         areas: np.ndarray, marker: bool, drop_wait: np.ndarray, dwell_kind: np.ndarray, dwell_until: np.ndarray,
         return_to_pickup: bool, forage_step: np.ndarray, returning: np.ndarray, margin: float, head: np.ndarray,
         nxt: np.ndarray, prev: np.ndarray, cell: np.ndarray, grid: np.ndarray) -> None:
    """A carrier at its drop point inside the right area (with marker drop points: as soon as
    it is ``margin`` inside the area, where the next task's searchers reach it), puts its
    resource down: the resource moves one stage on and the robot's work
    counter of that stage's task grows (and the resource, free again unless processed, is
    listed in the free index where it lies). With a drop wait [low, high] for the stage, it
    first stands there a uniform number of steps in that range, and the drop counts when they
    are over."""
    for i in range(pos.shape[0]):
        res = carrying[i]
        if not live[i] or res < 0 or dwell_kind[i] == HOLDING:
            continue
        stage = res_stage[res]
        if dwell_kind[i] == WAITING:
            if k < dwell_until[i]:
                continue
        else:
            if marker:
                if not well_inside(DROP_AREA[stage], pos[i, 0], pos[i, 1], margin, areas):
                    continue
            else:
                dx, dy = waypoint[i, 0] - pos[i, 0], waypoint[i, 1] - pos[i, 1]
                reached = np.sqrt(dx * dx + dy * dy) < reached_m
                if not (reached and area_at(pos[i, 0], pos[i, 1], areas) == DROP_AREA[stage]):
                    continue
            low, high = drop_wait[stage, 0], drop_wait[stage, 1]
            if high > 0:
                u = uniform_at(seed_key, WORLD_STREAM, i, k, 0, DROP_WAIT)
                wait = min(low + int(u * (high - low + 1)), high)
                if wait > 0:
                    dwell_kind[i], dwell_until[i] = WAITING, k + wait
                    continue
        dwell_kind[i] = MOVING
        res_stage[res] = stage + 1
        res_pos[res, 0], res_pos[res, 1] = pos[i, 0], pos[i, 1]
        res_carrier[res] = -1
        if stage + 1 < PROCESSED:
            insert(res, pos[i, 0], pos[i, 1], head, nxt, prev, cell, grid)
        carrying[i] = -1
        work[i, stage] += 1
        if return_to_pickup and stage == RAW and forage_step[i] >= 0:
            returning[i] = True


@nb.njit(cache=True)
def pick(k: int, seed_key: np.uint64, box: Box, pickup_radius: float, radius: float, live: np.ndarray,
         carrying: np.ndarray, activity: np.ndarray, leaving: np.ndarray, pos: np.ndarray, waypoint: np.ndarray,
         waypoint_step: np.ndarray, res_pos: np.ndarray, res_stage: np.ndarray, res_carrier: np.ndarray,
         forage_point: np.ndarray, forage_step: np.ndarray, marker: bool, pick_hold: np.ndarray,
         dwell_kind: np.ndarray, dwell_until: np.ndarray, head: np.ndarray, nxt: np.ndarray, prev: np.ndarray,
         cell: np.ndarray, grid: np.ndarray) -> None:
    """A searching robot picks the nearest free resource of its task's stage within reach
    (lower robot ids first when two want the same one), draws a drop point for it (with marker
    drop points: the next area's centre), and holds it where it stands for the stage's
    ``pick_hold`` steps before it carries it off. Candidates come from the free index (its
    cells are at least ``pickup_radius`` wide); a picked resource leaves it."""
    nx, ny = int(grid[1]), int(grid[2])
    r2 = pickup_radius * pickup_radius
    for i in range(pos.shape[0]):
        if not live[i] or carrying[i] >= 0 or activity[i] < 0 or leaving[i]:
            continue
        want = activity[i]  # the stage a task picks equals the task's index
        cx, cy = cell_at(pos[i, 0], pos[i, 1], grid)
        best, best_d2 = -1, np.inf
        for gx in range(max(cx - 1, 0), min(cx + 2, nx)):
            for gy in range(max(cy - 1, 0), min(cy + 2, ny)):
                r = head[gx * ny + gy]
                while r >= 0:
                    if res_stage[r] == want:
                        dx, dy = res_pos[r, 0] - pos[i, 0], res_pos[r, 1] - pos[i, 1]
                        d2 = dx * dx + dy * dy
                        if d2 <= r2 and (d2 < best_d2 or (d2 == best_d2 and r < best)):
                            best, best_d2 = r, d2
                    r = nxt[r]
        if best >= 0:
            carrying[i] = best
            res_carrier[best] = i
            remove(best, head, nxt, prev, cell)
            if res_stage[best] == RAW:
                forage_point[i, 0], forage_point[i, 1], forage_step[i] = res_pos[best, 0], res_pos[best, 1], k
            u0, u1 = 0.5, 0.5
            if not marker:
                u0 = uniform_at(seed_key, WORLD_STREAM, i, k, 0, DROP_POINT)
                u1 = uniform_at(seed_key, WORLD_STREAM, i, k, 1, DROP_POINT)
            x, y = point_in(DROP_AREA[res_stage[best]], u0, u1, 2 * radius, box)
            waypoint[i, 0], waypoint[i, 1], waypoint_step[i] = x, y, k
            hold = pick_hold[res_stage[best]]
            if hold > 0:
                dwell_kind[i], dwell_until[i] = HOLDING, k + hold


@nb.njit(cache=True)
def carry(pos: np.ndarray, res_pos: np.ndarray, carrying: np.ndarray) -> None:
    """Carried resources move with their carriers."""
    for i in range(pos.shape[0]):
        if carrying[i] >= 0:
            res_pos[carrying[i], 0], res_pos[carrying[i], 1] = pos[i, 0], pos[i, 1]
