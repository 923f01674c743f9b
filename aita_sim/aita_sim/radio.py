"""The radio medium: every transmission of the run passes through here.

A broadcast reaches each other robot in the arena unless the receiver is beyond
``comm_range`` (true positions) or noise loses it (probability ``p_noise``); of the packets
that arrive at a robot in one step it keeps at most ``capacity`` (one), chosen at random.
CAITA's report and reply legs are single transmissions, lost with ``p_noise``. Every draw is
keyed by (seed, sender, receiver, step), so the ROS radio node, which wraps this same
object, delivers exactly what the in-process engine does.

``draws`` says how a broadcast step is drawn. ``pairs`` (the default): every (sender,
receiver) pair in range draws its loss and its priority for the receiver's one slot, the
highest priority kept; the cost grows with the senders in range of each receiver (all
others at 40 robots, 650 of them in the crowd at a 1,000-robot nest). ``receivers``: each
receiver counts its senders in range (k), draws how many of them it lost (k coin flips, two
to a 64-bit draw, ``p_noise`` to 2^-32) and, unless it lost all, keeps one of the k, each as
likely. That is the same distribution: with independent losses and priorities the kept
packet is equally likely any of the k, whatever the number lost, so what arrives and the
counts are distributed as with ``pairs``; the draws themselves differ, so runs differ.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numba as nb
import numpy as np

from aita_allocators.core.interface import Inbox, Packets
from aita_allocators.core.random import (
    CounterRandom,
    Stream,
    other_key,
    robot_key,
    stream_key,
    uniform_at,
    uniform_of,
    word_of,
)
from aita_allocators.core.typed_config import require, sub

_LOSS, _CAPACITY = int(Stream.RADIO_LOSS), int(Stream.RADIO_CAPACITY)
_RECEIVER_LOSS, _RECEIVER_PICK = int(Stream.RECEIVER_LOSS), int(Stream.RECEIVER_PICK)
DRAWS = ("pairs", "receivers")


@dataclass(frozen=True)
class RadioParams:
    """Loss, range and capacity, and how a broadcast step is drawn."""

    p_noise: float
    comm_range: float
    capacity: int
    draws: str = "pairs"

    def validate(self, prefix: str) -> None:
        require(0.0 <= self.p_noise <= 1.0, sub(prefix, "p_noise"),
                f"must be a probability in [0, 1], got {self.p_noise}")
        require(self.comm_range >= 0, sub(prefix, "comm_range"), "must be >= 0 metres")
        require(self.capacity == 1, sub(prefix, "capacity"), "only a capacity of 1 packet per step is modelled")
        require(self.draws in DRAWS, sub(prefix, "draws"), f"must be one of {', '.join(DRAWS)}, got {self.draws!r}")


@dataclass
class RadioCounts:
    """What happened to transmissions. ``sent = lost + out_of_range + dropped_capacity + delivered``."""

    sent: int = 0
    lost: int = 0
    out_of_range: int = 0
    dropped_capacity: int = 0
    delivered: int = 0

    def add(self, other: RadioCounts) -> None:
        """Accumulate another step's counts."""
        for name in ("sent", "lost", "out_of_range", "dropped_capacity", "delivered"):
            setattr(self, name, getattr(self, name) + getattr(other, name))

    def as_dict(self) -> dict[str, int]:
        """The counts by name."""
        return {name: getattr(self, name) for name in ("sent", "lost", "out_of_range", "dropped_capacity", "delivered")}


@dataclass
class Delivery:
    """One step of broadcasts: which packet row each receiver got (or -1), and the counts."""

    packet: np.ndarray  # int [N] row into the step's packets, by receiver id
    counts: RadioCounts = field(default_factory=RadioCounts)


class Medium:
    """Loss, range and capacity for broadcasts and CAITA legs."""

    def __init__(self, params: RadioParams, rng: CounterRandom) -> None:
        self.params = params
        self.rng = rng

    def broadcast(self, step: int, senders: np.ndarray, positions: np.ndarray, listening: np.ndarray) -> Delivery:
        """Deliver one step of broadcasts. ``senders`` are robot ids (rows of the step's
        packets, in order), ``positions`` every robot's true position [N, 2], ``listening``
        which robots can receive [N]."""
        n = positions.shape[0]
        senders = np.asarray(senders, np.int64)
        receivers = np.flatnonzero(listening)
        if senders.size == 0 or receivers.size == 0:
            return Delivery(np.full(n, -1, np.int64))
        deliver = _deliver_by_receivers if self.params.draws == "receivers" else _deliver
        out, tally = deliver(self.rng.seed_key, step, senders, receivers, np.asarray(positions, np.float64),
                             self.params.comm_range, self.params.p_noise, n)
        sent, lost, out_of_range, arrived, delivered = tally.tolist()
        return Delivery(out, RadioCounts(sent=sent, lost=lost, out_of_range=out_of_range,
                                         dropped_capacity=arrived - delivered, delivered=delivered))

    def round_trip(self, step: int, robots: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """CAITA's two legs for the given robots' reports: which reached the nest, and which
        of those were answered by a reply that got back (both legs' draws in one compiled
        call: a ``REPORT_LOSS`` draw, then a ``REPLY_LOSS`` one, each keyed by robot and step)."""
        return _round_trip(self.rng.seed_key, int(step), np.asarray(robots, np.int64), self.params.p_noise)


_REPORT_LOSS, _REPLY_LOSS = int(Stream.REPORT_LOSS), int(Stream.REPLY_LOSS)


@nb.njit(cache=True)
def _round_trip(seed_key: np.uint64, step: int, robots: np.ndarray, p_noise: float) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`Medium.round_trip`: the reply's draw is made only where the report arrived (it
    is keyed by robot, so not drawing it elsewhere changes nothing)."""
    reached = np.empty(robots.shape[0], np.bool_)
    answered = np.zeros(robots.shape[0], np.bool_)
    for b in range(robots.shape[0]):
        reached[b] = uniform_at(seed_key, _REPORT_LOSS, robots[b], step, 0, 0) >= p_noise
        if reached[b]:
            answered[b] = uniform_at(seed_key, _REPLY_LOSS, robots[b], step, 0, 0) >= p_noise
    return reached, answered


@nb.njit(cache=True)
def _broadcast(seed_key: np.uint64, step: int, senders: np.ndarray, receivers: np.ndarray, positions: np.ndarray,
               range2: float, p_noise: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Every (sender, receiver) pair: in range? lost? Each receiver keeps the arrived packet
    with the highest random priority (the first row on a tie). Returns the packet row per
    robot and the tallies (sent, lost, out of range, arrived, delivered).

    The pass over a receiver's senders has no branches: both keyed draws are made for every
    pair and masked, so it compiles to vector instructions (about 5x faster than drawing only
    where needed); the draws, and so the deliveries, are the same."""
    out = np.full(n, -1, np.int64)
    tally = np.zeros(5, np.int64)
    m = senders.shape[0]
    # What depends on the sender only, gathered once: position and its parts of both keys.
    sx, sy = np.empty(m), np.empty(m)
    loss_key, priority_key = np.empty(m, np.uint64), np.empty(m, np.uint64)
    loss_base, priority_base = stream_key(seed_key, _LOSS, step), stream_key(seed_key, _CAPACITY, step)
    for row in range(m):
        s = senders[row]
        sx[row], sy[row] = positions[s, 0], positions[s, 1]
        loss_key[row] = loss_base ^ robot_key(s)
        priority_key[row] = priority_base ^ robot_key(s)
    priority = np.empty(m)
    for r in receivers:
        rx, ry, receiver = positions[r, 0], positions[r, 1], other_key(r)
        sent = out_of_range = lost = 0
        for row in range(m):
            dx, dy = sx[row] - rx, sy[row] - ry
            other = senders[row] != r
            near = dx * dx + dy * dy <= range2
            kept = uniform_of(loss_key[row] ^ receiver, 0) >= p_noise
            drawn = uniform_of(priority_key[row] ^ receiver, 0)
            sent += other
            out_of_range += other & (not near)
            lost += other & near & (not kept)
            priority[row] = drawn if other and near and kept else -1.0
        best, best_priority = -1, -1.0
        for row in range(m):
            if priority[row] > best_priority:
                best, best_priority = row, priority[row]
        tally[0] += sent
        tally[1] += lost
        tally[2] += out_of_range
        tally[3] += sent - out_of_range - lost
        if best >= 0:
            out[r] = best
            tally[4] += 1
    return out, tally


# Cells per range (a receiver scans the 5 x 5 cells around it: 6.25 r^2 of senders against
# 9 r^2 for cells of a whole range), cells per axis at most, and the cells a grid must have
# before it pays (measured: below it most receivers scan most senders, slower than the
# plain pass over every pair).
_CELLS_PER_RANGE = 2
_MAX_CELLS_PER_AXIS = 1024
_CELLS_WORTH_IT = 30


@nb.njit(cache=True)
def cell_size(senders: np.ndarray, positions: np.ndarray, comm_range: float) -> float:
    """The side of the grid's cells for this step's senders, or 0 when the plain pass over
    every pair is the cheaper one. A cell is never narrower than its share of the range (a
    receiver's senders in range lie in the cells around it), a hair wider so that rounding at
    a cell's edge cannot hide one."""
    if senders.shape[0] < 2:
        return 0.0
    x0 = x1 = positions[senders[0], 0]
    y0 = y1 = positions[senders[0], 1]
    for s in senders:
        x0, x1 = min(x0, positions[s, 0]), max(x1, positions[s, 0])
        y0, y1 = min(y0, positions[s, 1]), max(y1, positions[s, 1])
    cell = max(comm_range / _CELLS_PER_RANGE * (1.0 + 1e-6) + 1e-9, max(x1 - x0, y1 - y0) / (_MAX_CELLS_PER_AXIS - 1))
    cells = (np.floor((x1 - x0) / cell) + 1) * (np.floor((y1 - y0) / cell) + 1)
    return cell if cells >= _CELLS_WORTH_IT else 0.0


@nb.njit(cache=True)
def _deliver(seed_key: np.uint64, step: int, senders: np.ndarray, receivers: np.ndarray, positions: np.ndarray,
             comm_range: float, p_noise: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """A step's deliveries by the cheaper of the two passes (the same results)."""
    cell = cell_size(senders, positions, comm_range)
    if cell > 0:
        return _broadcast_by_cells(seed_key, step, senders, receivers, positions, comm_range ** 2, p_noise, n, cell)
    return _broadcast(seed_key, step, senders, receivers, positions, comm_range ** 2, p_noise, n)


@nb.njit(cache=True)
def _grid(senders: np.ndarray, positions: np.ndarray, cell: float,
          rows: np.ndarray) -> tuple[float, float, float, int, int, np.ndarray, np.ndarray]:
    """The senders on a grid of cells at least ``cell`` wide (at most so many cells per
    axis) from their lowest corner: that corner, the cells' width, columns and rows, where
    each cell's senders begin in ``order`` (column by column, a column's cells one run) and
    ``order`` itself, the sender rows sorted by cell (a counting sort, in the order of
    ``rows`` within a cell)."""
    m = senders.shape[0]
    x0, y0 = positions[senders[0], 0], positions[senders[0], 1]
    x1, y1 = x0, y0
    for row in range(m):
        x0, y0 = min(x0, positions[senders[row], 0]), min(y0, positions[senders[row], 1])
        x1, y1 = max(x1, positions[senders[row], 0]), max(y1, positions[senders[row], 1])
    cell = max(cell, max(x1 - x0, y1 - y0) / (_MAX_CELLS_PER_AXIS - 1))
    gx = gy = 1
    cx, cy = np.empty(m, np.int64), np.empty(m, np.int64)
    for row in range(m):
        cx[row] = int((positions[senders[row], 0] - x0) / cell)
        cy[row] = int((positions[senders[row], 1] - y0) / cell)
        gx, gy = max(gx, cx[row] + 1), max(gy, cy[row] + 1)
    start = np.zeros(gx * gy + 1, np.int64)
    for row in range(m):
        start[cx[row] * gy + cy[row] + 1] += 1
    for c in range(gx * gy):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(m, np.int64)
    for row in rows:
        c = cx[row] * gy + cy[row]
        order[fill[c]] = row
        fill[c] += 1
    return x0, y0, cell, gx, gy, start, order


@nb.njit(cache=True)
def _in_order(senders: np.ndarray, positions: np.ndarray, order: np.ndarray,
              n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The senders in the grid's ``order``: their x, y, row and robot id, and by robot id
    how many rows it sends (a robot does not hear its own)."""
    m = senders.shape[0]
    sx, sy, srow, sid = np.empty(m), np.empty(m), np.empty(m, np.int64), np.empty(m, np.int64)
    sent_by = np.zeros(n, np.int64)
    for k in range(m):
        row = order[k]
        s = senders[row]
        sx[k], sy[k], srow[k], sid[k] = positions[s, 0], positions[s, 1], row, s
        sent_by[s] += 1
    return sx, sy, srow, sid, sent_by


@nb.njit(cache=True)
def _broadcast_by_cells(seed_key: np.uint64, step: int, senders: np.ndarray, receivers: np.ndarray,
                        positions: np.ndarray, range2: float, p_noise: float, n: int,
                        cell: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_broadcast`'s deliveries and tallies, each receiver looking only at the senders
    of the grid cells around it (the others are out of range: counted, never drawn).
    The draws are keyed by pair, so which pairs are drawn changes no draw; a tie in priority
    goes to the first row, as there."""
    out = np.full(n, -1, np.int64)
    tally = np.zeros(5, np.int64)
    m = senders.shape[0]
    x0, y0, cell, gx, gy, start, order = _grid(senders, positions, cell, np.arange(m))
    sx, sy, srow, sid, sent_by = _in_order(senders, positions, order, n)
    loss_key, priority_key = np.empty(m, np.uint64), np.empty(m, np.uint64)
    loss_base, priority_base = stream_key(seed_key, _LOSS, step), stream_key(seed_key, _CAPACITY, step)
    for k in range(m):
        loss_key[k], priority_key[k] = loss_base ^ robot_key(sid[k]), priority_base ^ robot_key(sid[k])
    reach = int(np.ceil(np.sqrt(range2) / cell))  # cells a range spans
    priority = np.empty(m)
    for r in receivers:
        rx, ry, receiver = positions[r, 0], positions[r, 1], other_key(r)
        ix, iy = int(np.floor((rx - x0) / cell)), int(np.floor((ry - y0) / cell))
        near_count = lost = 0
        best, best_priority = -1, -1.0
        # Cells sort by column, then row: a column's cells around the receiver are one run.
        low, high = max(iy - reach, 0), min(iy + reach + 1, gy)
        for ax in range(max(ix - reach, 0), min(ix + reach + 1, gx)):
            if low >= high:
                break
            lo, hi = start[ax * gy + low], start[ax * gy + high]
            # Slices, not offsets: over a view the loop compiles to vector instructions (~3x).
            xs, ys, ids, rows = sx[lo:hi], sy[lo:hi], sid[lo:hi], srow[lo:hi]
            losses, priorities, drawn_at = loss_key[lo:hi], priority_key[lo:hi], priority[lo:hi]
            for q in range(hi - lo):  # branch-free, as in the plain pass
                dx, dy = xs[q] - rx, ys[q] - ry
                near = (dx * dx + dy * dy <= range2) & (ids[q] != r)
                kept = uniform_of(losses[q] ^ receiver, 0) >= p_noise
                drawn = uniform_of(priorities[q] ^ receiver, 0)
                near_count += near
                lost += near & (not kept)
                drawn_at[q] = drawn if near and kept else -1.0
            for q in range(hi - lo):
                p = drawn_at[q]
                if p > best_priority or (p == best_priority and p >= 0.0 and rows[q] < best):
                    best, best_priority = rows[q], p
        sent = m - sent_by[r]
        tally[0] += sent
        tally[1] += lost
        tally[2] += sent - near_count
        tally[3] += near_count - lost
        if best >= 0:
            out[r] = best
            tally[4] += 1
    return out, tally


@nb.njit(cache=True)
def _deliver_by_receivers(seed_key: np.uint64, step: int, senders: np.ndarray, receivers: np.ndarray,
                          positions: np.ndarray, comm_range: float, p_noise: float,
                          n: int) -> tuple[np.ndarray, np.ndarray]:
    """``draws: receivers`` (see the module): each receiver finds its k senders in range on a
    grid of cells half a range wide, draws its losses as a count and keeps one of the k.

    The k are listed in one order whatever the senders' rows: by cell (a grid that depends
    only on the senders' positions and the range), then by robot id, so that the kept
    packet is the same however the step's rows come. Returns what :func:`_deliver` does."""
    out = np.full(n, -1, np.int64)
    tally = np.zeros(5, np.int64)
    m = senders.shape[0]
    # The senders by cell, by robot id within a cell.
    x0, y0, cell, gx, gy, start, order = _grid(senders, positions, comm_range / _CELLS_PER_RANGE * (1.0 + 1e-6) + 1e-9,
                                               np.argsort(senders, kind="mergesort"))
    sx, sy, srow, sid, sent_by = _in_order(senders, positions, order, n)
    range2 = comm_range * comm_range
    reach = int(np.ceil(comm_range / cell))
    # A coin is lost when its 32 bits fall below this: p_noise to 2^-32 (1 loses every coin).
    lose_below = np.uint64(min(int(round(p_noise * 4294967296.0)), 4294967296))
    low_bits = np.uint64(0xFFFFFFFF)
    loss_base, pick_base = stream_key(seed_key, _RECEIVER_LOSS, step), stream_key(seed_key, _RECEIVER_PICK, step)
    runs = 2 * reach + 1
    run_lo, run_hi, run_near = np.empty(runs, np.int64), np.empty(runs, np.int64), np.empty(runs, np.int64)
    for r in receivers:
        rx, ry = positions[r, 0], positions[r, 1]
        ix, iy = int(np.floor((rx - x0) / cell)), int(np.floor((ry - y0) / cell))
        # The senders in range counted a run of cells (a column's cells around the receiver)
        # at a time: a branch-free count over slices compiles to vector instructions.
        near = used = 0
        low, high = max(iy - reach, 0), min(iy + reach + 1, gy)
        for ax in range(max(ix - reach, 0), min(ix + reach + 1, gx)):
            if low >= high:
                break
            lo, hi = start[ax * gy + low], start[ax * gy + high]
            xs, ys, ids = sx[lo:hi], sy[lo:hi], sid[lo:hi]
            count = 0
            for q in range(hi - lo):
                dx, dy = xs[q] - rx, ys[q] - ry
                count += (dx * dx + dy * dy <= range2) & (ids[q] != r)
            run_lo[used], run_hi[used], run_near[used] = lo, hi, count
            used += 1
            near += count
        key = loss_base ^ robot_key(r)
        lost = np.int64(0)
        for j in range((near + 1) // 2):  # two coins a draw: the low and the high 32 bits
            word = word_of(key, j)
            lost += (word & low_bits) < lose_below
            lost += ((word >> np.uint64(32)) < lose_below) & (2 * j + 1 < near)
        sent = m - sent_by[r]
        tally[0] += sent
        tally[1] += lost
        tally[2] += sent - near
        tally[3] += near - lost
        if lost < near:
            # The kept one: the j-th of the k in their order (by run, then within the run).
            j = min(int(uniform_of(pick_base ^ robot_key(r), 0) * near), near - 1)
            run = 0
            while j >= run_near[run]:
                j -= run_near[run]
                run += 1
            for q in range(run_lo[run], run_hi[run]):
                dx, dy = sx[q] - rx, sy[q] - ry
                if dx * dx + dy * dy <= range2 and sid[q] != r:
                    if j == 0:
                        out[r] = srow[q]
                        break
                    j -= 1
            tally[4] += 1
    return out, tally


def inbox_for(delivery: Delivery, packets: Packets, robot_ids: np.ndarray) -> Inbox:
    """The inbox of a batch of robots from a step's delivery."""
    return Inbox(packet=delivery.packet[np.asarray(robot_ids, np.int64)], packets=packets)
