"""A counter-based random generator: every draw is a pure function of (seed, stream, robot, step).

The same robot gets the same numbers at the same step whether it runs alone in its own ROS
node or in a batch of 10,000 in the in-process engine, and whatever order messages arrive in.
That is what makes the two engines give identical runs. The mixing function is SplitMix64.
"""
from __future__ import annotations

from enum import IntEnum

import numpy as np

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
# Odd multipliers that spread each key component over all 64 bits before mixing.
_K_STREAM = np.uint64(0xD6E8FEB86659FD93)
_K_ROBOT = np.uint64(0xA0761D6478BD642F)
_K_STEP = np.uint64(0xE7037ED1A0B428DB)
_K_INDEX = np.uint64(0x8EBC6AF09C88C6E3)
_K_OTHER = np.uint64(0x589965CC75374CC3)


class Stream(IntEnum):
    """Independent random streams, one per kind of decision, so adding a draw to one
    decision never shifts the numbers of another."""

    AITA = 1
    FEEDBACK = 4
    RND_TASK = 5
    PSI_INIT = 6
    PSI_MOVE = 7
    THRESHOLD_TASK = 8
    THRESHOLD_ENGAGE = 9
    THRESHOLD_QUIT = 10
    GOSSIP_WINDOW = 11
    RADIO_LOSS = 20
    RADIO_CAPACITY = 21
    REPORT_LOSS = 22
    REPLY_LOSS = 23
    # ``radio.draws: receivers``: a receiver's losses as a count, and the packet it keeps.
    RECEIVER_LOSS = 24
    RECEIVER_PICK = 25
    WORLD = 30
    MODEL = 40


def _mix(x: np.ndarray) -> np.ndarray:
    x = (x ^ (x >> np.uint64(30))) * _MIX1
    x = (x ^ (x >> np.uint64(27))) * _MIX2
    return x ^ (x >> np.uint64(31))


class CounterRandom:
    """The run's one seeded generator. Draws are keyed, not sequential."""

    def __init__(self, seed: int) -> None:
        if seed < 0:
            raise ValueError(f"seed must be >= 0, got {seed}")
        self.seed = int(seed)
        self._seed_key = _mix(np.asarray([self.seed], dtype=np.uint64) * _GOLDEN + _GOLDEN)[0]

    @property
    def seed_key(self) -> np.uint64:
        """The mixed seed, for compiled loops that draw with :func:`uniform_at`."""
        return self._seed_key

    def bits(self, stream: Stream, robots: np.ndarray | int, step: int, count: int = 1,
             other: np.ndarray | int = 0) -> np.ndarray:
        """64-bit random words, shape ``robots.shape + (count,)``; ``other`` is a second id
        (e.g. the receiver of a transmission)."""
        robots_arr = np.asarray(robots, dtype=np.uint64)
        other_arr = np.asarray(other, dtype=np.uint64)
        with np.errstate(over="ignore"):
            key = (self._seed_key
                   ^ (np.uint64(int(stream)) * _K_STREAM)
                   ^ (np.uint64(step) * _K_STEP))
            key = key ^ (robots_arr * _K_ROBOT) ^ (other_arr * _K_OTHER)
            index = np.arange(count, dtype=np.uint64) * _K_INDEX
            return _mix(_mix(key[..., None] ^ index) + _GOLDEN)

    def uniform(self, stream: Stream, robots: np.ndarray | int, step: int, count: int = 1,
                other: np.ndarray | int = 0) -> np.ndarray:
        """Uniform floats in [0, 1), shape ``robots.shape + (count,)``."""
        robots_arr = np.asarray(robots)
        if robots_arr.ndim == 1 and np.ndim(other) == 0:
            # The common case, compiled: the same words as bits(), without its dozen array passes.
            return uniform_block(self._seed_key, int(stream), robots_arr.astype(np.int64), int(step), int(count),
                                  int(other))
        words = self.bits(stream, robots, step, count, other)
        return (words >> np.uint64(11)).astype(np.float64) * (1.0 / 9007199254740992.0)

    def integers(self, stream: Stream, robots: np.ndarray | int, step: int, high: np.ndarray | int,
                 count: int = 1) -> np.ndarray:
        """Uniform integers in [0, high), shape ``robots.shape + (count,)``."""
        u = self.uniform(stream, robots, step, count)
        high_arr = np.asarray(high)
        if high_arr.ndim:
            high_arr = high_arr[..., None]
        return np.minimum((u * high_arr).astype(np.int64), np.maximum(high_arr - 1, 0))


# ------------------------------------------------------------------ compiled scalar form
# The same generator for compiled inner loops (numba): one draw at a time, bit-identical to
# CounterRandom.uniform(stream, robot, step, index + 1, other)[..., index].
import numba as _nb  # noqa: E402

_U64 = _nb.uint64


@_nb.njit(cache=True, inline="always")
def _mix_scalar(x: np.uint64) -> np.uint64:
    x = (x ^ (x >> _U64(30))) * _MIX1
    x = (x ^ (x >> _U64(27))) * _MIX2
    return x ^ (x >> _U64(31))


@_nb.njit(cache=True, inline="always")
def stream_key(seed_key: np.uint64, stream: int, step: int) -> np.uint64:
    """The part of a draw's key shared by every robot at one (stream, step); a key is this
    XOR :func:`robot_key` XOR :func:`other_key` (XOR commutes, so loops over many pairs
    compute each part once)."""
    return _U64(seed_key) ^ (_U64(stream) * _K_STREAM) ^ (_U64(step) * _K_STEP)


@_nb.njit(cache=True, inline="always")
def robot_key(robot: int) -> np.uint64:
    """A robot's part of a draw's key."""
    return _U64(robot) * _K_ROBOT


@_nb.njit(cache=True, inline="always")
def other_key(other: int) -> np.uint64:
    """The second id's part of a draw's key (a receiver, a salt)."""
    return _U64(other) * _K_OTHER


@_nb.njit(cache=True, inline="always")
def word_of(key: np.uint64, index: int) -> np.uint64:
    """Draw ``index`` of a whole key as its 64 random bits (:func:`uniform_of` keeps 53)."""
    return _mix_scalar(_mix_scalar(key ^ (_U64(index) * _K_INDEX)) + _GOLDEN)


@_nb.njit(cache=True, inline="always")
def uniform_of(key: np.uint64, index: int) -> float:
    """Draw ``index`` of a whole key, as a uniform in [0, 1). Branch-free, so a loop of
    these over many keys compiles to vector instructions."""
    return float(word_of(key, index) >> _U64(11)) * (1.0 / 9007199254740992.0)


@_nb.njit(cache=True, inline="always")
def uniform_at(seed_key: np.uint64, stream: int, robot: int, step: int, index: int, other: int) -> float:
    """One keyed uniform in [0, 1): the draw ``index`` of (stream, robot, step, other)."""
    return uniform_of(stream_key(seed_key, stream, step) ^ robot_key(robot) ^ other_key(other), index)


@_nb.njit(cache=True)
def uniform_block(seed_key: np.uint64, stream: int, robots: np.ndarray, step: int, count: int,
                  other: int) -> np.ndarray:
    """``CounterRandom.uniform`` for a 1-D batch of robots and one ``other`` (callable from
    compiled rounds that draw their own coins)."""
    out = np.empty((robots.shape[0], count))
    for b in range(robots.shape[0]):
        for i in range(count):
            out[b, i] = uniform_at(seed_key, stream, robots[b], step, i, other)
    return out
