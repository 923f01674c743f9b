"""The radio medium: every transmission of the run passes through here.

A broadcast reaches each other robot in the arena unless the receiver is beyond
``comm_range`` (true positions) or noise loses it (probability ``p_noise``); of the packets
that arrive at a robot in one step it keeps at most ``capacity`` (one), chosen at random.
CAITA's report and reply legs are single transmissions, lost with ``p_noise``. Every draw is
keyed by (seed, sender, receiver, step), so the ROS radio node, which wraps this same
object, delivers exactly what the in-process engine does.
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
    uniform_block,
    uniform_of,
)
from aita_allocators.core.typed_config import require, sub

_LOSS, _CAPACITY = int(Stream.RADIO_LOSS), int(Stream.RADIO_CAPACITY)


@dataclass(frozen=True)
class RadioParams:
    """Loss, range and capacity."""

    p_noise: float
    comm_range: float
    capacity: int

    def validate(self, prefix: str) -> None:
        require(0.0 <= self.p_noise <= 1.0, sub(prefix, "p_noise"),
                f"must be a probability in [0, 1], got {self.p_noise}")
        require(self.comm_range >= 0, sub(prefix, "comm_range"), "must be >= 0 metres")
        require(self.capacity == 1, sub(prefix, "capacity"), "only a capacity of 1 packet per step is modelled")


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
        out, tally = _broadcast(self.rng.seed_key, step, senders, receivers, np.asarray(positions, np.float64),
                                self.params.comm_range ** 2, self.params.p_noise, n)
        sent, lost, out_of_range, arrived, delivered = tally.tolist()
        return Delivery(out, RadioCounts(sent=sent, lost=lost, out_of_range=out_of_range,
                                         dropped_capacity=arrived - delivered, delivered=delivered))

    def leg(self, step: int, robots: np.ndarray, stream: Stream) -> np.ndarray:
        """Which of the given robots' single transmissions (a report, or a reply to them)
        get through the noise."""
        # The generator's compiled block directly: CounterRandom.uniform's checks cost more
        # than the draws of a step's few reports.
        draws = uniform_block(self.rng.seed_key, int(stream), np.asarray(robots, np.int64), int(step), 1, 0)
        return draws[:, 0] >= self.params.p_noise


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


def inbox_for(delivery: Delivery, packets: Packets, robot_ids: np.ndarray) -> Inbox:
    """The inbox of a batch of robots from a step's delivery."""
    return Inbox(packet=delivery.packet[np.asarray(robot_ids, np.int64)], packets=packets)
