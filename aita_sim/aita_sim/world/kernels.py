"""The world's inner loops, compiled with numba: one pass over the robots per phase instead
of dozens of small numpy calls (at 40 robots numpy's per-call overhead was most of a step).

Each kernel is a pure function of arrays and scalars; it updates the arrays it is given in
place. Random draws use :func:`aita_allocators.core.random.uniform_at`, keyed exactly as the
numpy generator, so a kernel's draws are the same whatever batch it runs in.

Neighbours are found with a cell list over the (closed, bounded) arena: the cost per robot
does not grow with the swarm.
"""
from __future__ import annotations

import numba as nb
import numpy as np

from aita_allocators.core.random import Stream, uniform_at
from aita_sim.world.arena import DUMP, FORAGE, TRANSIT, WASTE

# Resource stages, as in aita_msgs/WorldSnapshot. A task picks the stage equal to its index.
RAW, DUMPED, IN_TRANSIT, PROCESSED = 0, 1, 2, 3
# Per task (forage, process, clean): the area searched and the area dropped in; per stage
# of a carried resource, the area it is dropped in.
SEARCH_AREA = np.array([FORAGE, DUMP, TRANSIT], np.int64)
DROP_AREA = np.array([DUMP, TRANSIT, WASTE], np.int64)
WORLD_STREAM = int(Stream.WORLD)
SALT_WAYPOINT, SALT_PICK, SALT_REDRAW_DROP = 2, 4, 5
# Below this many robots checking every pair is cheaper than building a cell list.
DENSE_LIMIT = 64


@nb.njit(cache=True, inline="always")
def area_at(x: float, y: float, areas: np.ndarray) -> int:
    """Area code of one point (FORAGE outside the nest areas)."""
    code = FORAGE
    for c in range(1, 4):
        if areas[c, 0] <= x <= areas[c, 2] and areas[c, 1] <= y <= areas[c, 3]:
            code = c
    return code


@nb.njit(cache=True, inline="always")
def point_in(code: int, u0: float, u1: float, margin: float, half_w: float, half_h: float,
             areas: np.ndarray) -> tuple[float, float]:
    """A point inside an area (FORAGE: anywhere in the box) from two uniforms."""
    if code == FORAGE:
        lo_x, lo_y, hi_x, hi_y = -half_w + margin, -half_h + margin, half_w - margin, half_h - margin
    else:
        lo_x, lo_y = areas[code, 0] + margin, areas[code, 1] + margin
        hi_x, hi_y = areas[code, 2] - margin, areas[code, 3] - margin
    return lo_x + u0 * (hi_x - lo_x), lo_y + u1 * (hi_y - lo_y)


@nb.njit(cache=True)
def areas_of(pos: np.ndarray, areas: np.ndarray) -> np.ndarray:
    """Area code of each point [N, 2]."""
    out = np.empty(pos.shape[0], np.uint8)
    for i in range(pos.shape[0]):
        out[i] = area_at(pos[i, 0], pos[i, 1], areas)
    return out


@nb.njit(cache=True)
def _cell_list(pos: np.ndarray, members: np.ndarray, cell: float, half_w: float, half_h: float
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int, int, float]:
    """Chains of ``members`` per grid cell: head[cell] -> first member row, nxt[row] -> next.
    Cells are at least ``cell`` wide (queries look at adjacent cells only) and no smaller than
    one member per cell on average (a sparse crowd must not cost a huge, empty grid)."""
    cell = max(cell, np.sqrt(4 * half_w * half_h / max(members.shape[0], 1)))
    nx = int(2 * half_w / cell) + 1
    ny = int(2 * half_h / cell) + 1
    head = np.full(nx * ny, -1, np.int64)
    nxt = np.full(members.shape[0], -1, np.int64)
    cells = np.empty(members.shape[0], np.int64)
    for row in range(members.shape[0] - 1, -1, -1):
        p = members[row]
        cx = min(max(int((pos[p, 0] + half_w) / cell), 0), nx - 1)
        cy = min(max(int((pos[p, 1] + half_h) / cell), 0), ny - 1)
        c = cx * ny + cy
        cells[row] = c
        nxt[row] = head[c]
        head[c] = row
    return head, nxt, cells, nx, ny, cell


@nb.njit(cache=True)
def close_pairs(pos: np.ndarray, members: np.ndarray, radius: float, half_w: float, half_h: float
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every unordered pair of ``members`` (robot ids) closer than ``radius``: (i, j, d),
    i and j robot ids, each pair once."""
    m = members.shape[0]
    if m <= DENSE_LIMIT:
        cap = m * (m - 1) // 2 + 1
        pi, pj, pd = np.empty(cap, np.int64), np.empty(cap, np.int64), np.empty(cap, np.float64)
        n = 0
        r2 = radius * radius
        for row in range(m):
            a = members[row]
            for other in range(row + 1, m):
                b = members[other]
                dx, dy = pos[a, 0] - pos[b, 0], pos[a, 1] - pos[b, 1]
                d2 = dx * dx + dy * dy
                if d2 <= r2:
                    pi[n], pj[n], pd[n] = a, b, np.sqrt(d2)
                    n += 1
        return pi[:n], pj[:n], pd[:n]
    head, nxt, cells, nx, ny, _ = _cell_list(pos, members, radius, half_w, half_h)
    empty_i, empty_d = np.empty(0, np.int64), np.empty(0, np.float64)
    n = _cell_pairs(pos, members, radius, head, nxt, cells, nx, ny, empty_i, empty_i, empty_d, False)
    pi, pj, pd = np.empty(n, np.int64), np.empty(n, np.int64), np.empty(n, np.float64)
    _cell_pairs(pos, members, radius, head, nxt, cells, nx, ny, pi, pj, pd, True)
    return pi, pj, pd


@nb.njit(cache=True)
def _cell_pairs(pos: np.ndarray, members: np.ndarray, radius: float, head: np.ndarray, nxt: np.ndarray,
                cells: np.ndarray, nx: int, ny: int, pi: np.ndarray, pj: np.ndarray, pd: np.ndarray,
                fill: bool) -> int:
    """Count (and with ``fill``, write) the close pairs found through the cell list."""
    n = 0
    r2 = radius * radius
    for row in range(members.shape[0]):
        a = members[row]
        cx, cy = cells[row] // ny, cells[row] % ny
        for gx in range(max(cx - 1, 0), min(cx + 2, nx)):
            for gy in range(max(cy - 1, 0), min(cy + 2, ny)):
                other = head[gx * ny + gy]
                while other >= 0:
                    if other > row:
                        b = members[other]
                        dx, dy = pos[a, 0] - pos[b, 0], pos[a, 1] - pos[b, 1]
                        d2 = dx * dx + dy * dy
                        if d2 <= r2:
                            if fill:
                                pi[n], pj[n], pd[n] = a, b, np.sqrt(d2)
                            n += 1
                    other = nxt[other]
    return n


@nb.njit(cache=True)
def choose_goals(k: int, seed_key: np.uint64, live: np.ndarray, carrying: np.ndarray, go_home: np.ndarray,
                 changed: np.ndarray, activity: np.ndarray, pos: np.ndarray, waypoint: np.ndarray,
                 waypoint_step: np.ndarray, carried_stage: np.ndarray, radius: float, reached_m: float,
                 timeout: int, half_w: float, half_h: float, areas: np.ndarray, stop: np.ndarray,
                 forage_point: np.ndarray, forage_step: np.ndarray, memory_steps: int, memory_radius: float) -> None:
    """Waypoints: a searcher draws a new one in its task's area when it reached the old one,
    waited too long, changed activity or the old one lies in the wrong area; a carrier whose
    drop point is unreachable for long gets a new one. Fills ``stop`` (idle at home, or not live)."""
    for i in range(pos.shape[0]):
        carries = carrying[i] >= 0
        stale = k - waypoint_step[i] >= timeout
        if live[i] and carries and stale:
            x, y = point_in(DROP_AREA[carried_stage[i]], uniform_at(seed_key, WORLD_STREAM, i, k, 0, SALT_REDRAW_DROP),
                            uniform_at(seed_key, WORLD_STREAM, i, k, 1, SALT_REDRAW_DROP), 2 * radius, half_w, half_h,
                            areas)
            waypoint[i, 0], waypoint[i, 1], waypoint_step[i] = x, y, k
        region = SEARCH_AREA[activity[i]] if activity[i] >= 0 else DUMP
        if go_home[i] and not carries:
            region = DUMP
        dx, dy = waypoint[i, 0] - pos[i, 0], waypoint[i, 1] - pos[i, 1]
        reached = np.sqrt(dx * dx + dy * dy) < reached_m
        wrong = region != FORAGE and area_at(waypoint[i, 0], waypoint[i, 1], areas) != region
        if live[i] and not carries and (reached or stale or changed[i] or wrong):
            u0 = uniform_at(seed_key, WORLD_STREAM, i, k, 0, SALT_WAYPOINT)
            u1 = uniform_at(seed_key, WORLD_STREAM, i, k, 1, SALT_WAYPOINT)
            if region == FORAGE and memory_steps > 0 and forage_step[i] >= 0 and k - forage_step[i] <= memory_steps:
                # Back to where the last raw resource was found: a point in the square around it.
                lo = 2 * radius
                x = min(max(forage_point[i, 0] + (2 * u0 - 1) * memory_radius, -half_w + lo), half_w - lo)
                y = min(max(forage_point[i, 1] + (2 * u1 - 1) * memory_radius, -half_h + lo), half_h - lo)
            else:
                x, y = point_in(region, u0, u1, 2 * radius, half_w, half_h, areas)
            waypoint[i, 0], waypoint[i, 1], waypoint_step[i] = x, y, k
        idle_home = activity[i] < 0 and not carries and area_at(pos[i, 0], pos[i, 1], areas) == DUMP
        stop[i] = (not live[i]) or idle_home


@nb.njit(cache=True)
def repulsion(pos: np.ndarray, active: np.ndarray, live: np.ndarray, radius: float, sensor_range: float,
              half_w: float, half_h: float) -> np.ndarray:
    """What the proximity sensors feel: a push away from robots and walls within range."""
    n = pos.shape[0]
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
          avoid_gain: float, turn_gain: float, max_speed: float, wheel_base: float, dt: float) -> None:
    """Steer each differential-drive Thymio toward its goal (plus the avoidance push), wheel
    speeds limited to the top speed, and integrate one ``dt``."""
    omega_max = 2 * max_speed / wheel_base
    for i in range(pos.shape[0]):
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
def clamp(pos: np.ndarray, radius: float, half_w: float, half_h: float) -> None:
    """Keep every disc inside the box."""
    for i in range(pos.shape[0]):
        pos[i, 0] = min(max(pos[i, 0], -half_w + radius), half_w - radius)
        pos[i, 1] = min(max(pos[i, 1], -half_h + radius), half_h - radius)


@nb.njit(cache=True)
def contacts(pos: np.ndarray, active: np.ndarray, radius: float, passes: int, half_w: float, half_h: float) -> None:
    """Robots are rigid discs in a closed box: push overlapping pairs apart (all pairs of a
    pass at once), clamp to the walls, repeat."""
    members = np.flatnonzero(active)
    shift = np.zeros((pos.shape[0], 2))
    for _ in range(passes):
        i, j, d = close_pairs(pos, members, 2 * radius, half_w, half_h)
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
        clamp(pos, radius, half_w, half_h)
    clamp(pos, radius, half_w, half_h)


@nb.njit(cache=True)
def drop(live: np.ndarray, carrying: np.ndarray, pos: np.ndarray, waypoint: np.ndarray, work: np.ndarray,
         res_pos: np.ndarray, res_stage: np.ndarray, res_carrier: np.ndarray, reached_m: float,
         areas: np.ndarray) -> None:
    """A carrier at its drop point, inside the right area, puts its resource down: the
    resource moves one stage on and the robot's work counter of that stage's task grows."""
    for i in range(pos.shape[0]):
        res = carrying[i]
        if not live[i] or res < 0:
            continue
        stage = res_stage[res]
        dx, dy = waypoint[i, 0] - pos[i, 0], waypoint[i, 1] - pos[i, 1]
        if np.sqrt(dx * dx + dy * dy) < reached_m and area_at(pos[i, 0], pos[i, 1], areas) == DROP_AREA[stage]:
            res_stage[res] = stage + 1
            res_pos[res, 0], res_pos[res, 1] = pos[i, 0], pos[i, 1]
            res_carrier[res] = -1
            carrying[i] = -1
            work[i, stage] += 1


@nb.njit(cache=True)
def pick(k: int, seed_key: np.uint64, live: np.ndarray, carrying: np.ndarray, activity: np.ndarray,
         leaving: np.ndarray, pos: np.ndarray, waypoint: np.ndarray, waypoint_step: np.ndarray,
         res_pos: np.ndarray, res_stage: np.ndarray, res_carrier: np.ndarray, pickup_radius: float,
         radius: float, half_w: float, half_h: float, areas: np.ndarray, forage_point: np.ndarray,
         forage_step: np.ndarray) -> None:
    """A searching robot picks the nearest free resource of its task's stage within reach
    (lower robot ids first when two want the same one) and draws a drop point for it."""
    free = np.flatnonzero((res_carrier < 0) & (res_stage < PROCESSED))
    if free.shape[0] == 0:
        return
    head, nxt, _, nx, ny, cell = _cell_list(res_pos, free, pickup_radius, half_w, half_h)
    r2 = pickup_radius * pickup_radius
    for i in range(pos.shape[0]):
        if not live[i] or carrying[i] >= 0 or activity[i] < 0 or leaving[i]:
            continue
        want = activity[i]  # the stage a task picks equals the task's index
        cx = min(max(int((pos[i, 0] + half_w) / cell), 0), nx - 1)
        cy = min(max(int((pos[i, 1] + half_h) / cell), 0), ny - 1)
        best, best_d2 = -1, np.inf
        for gx in range(max(cx - 1, 0), min(cx + 2, nx)):
            for gy in range(max(cy - 1, 0), min(cy + 2, ny)):
                row = head[gx * ny + gy]
                while row >= 0:
                    r = free[row]
                    if res_stage[r] == want and res_carrier[r] < 0:
                        dx, dy = res_pos[r, 0] - pos[i, 0], res_pos[r, 1] - pos[i, 1]
                        d2 = dx * dx + dy * dy
                        if d2 <= r2 and (d2 < best_d2 or (d2 == best_d2 and r < best)):
                            best, best_d2 = r, d2
                    row = nxt[row]
        if best >= 0:
            carrying[i] = best
            res_carrier[best] = i
            if res_stage[best] == RAW:
                forage_point[i, 0], forage_point[i, 1], forage_step[i] = res_pos[best, 0], res_pos[best, 1], k
            x, y = point_in(DROP_AREA[res_stage[best]], uniform_at(seed_key, WORLD_STREAM, i, k, 0, SALT_PICK),
                            uniform_at(seed_key, WORLD_STREAM, i, k, 1, SALT_PICK), 2 * radius, half_w, half_h, areas)
            waypoint[i, 0], waypoint[i, 1], waypoint_step[i] = x, y, k


@nb.njit(cache=True)
def carry(pos: np.ndarray, res_pos: np.ndarray, carrying: np.ndarray) -> None:
    """Carried resources move with their carriers."""
    for i in range(pos.shape[0]):
        if carrying[i] >= 0:
            res_pos[carrying[i], 0], res_pos[carrying[i], 1] = pos[i, 0], pos[i, 1]


@nb.njit(cache=True)
def travelled(old: np.ndarray, pos: np.ndarray, live: np.ndarray, distance: np.ndarray) -> None:
    """Add each live robot's displacement to its odometer."""
    for i in range(pos.shape[0]):
        if live[i]:
            dx, dy = pos[i, 0] - old[i, 0], pos[i, 1] - old[i, 1]
            distance[i] += np.sqrt(dx * dx + dy * dy)
