"""The counter-based generator: keyed, batch-independent, uniform."""
from __future__ import annotations

import numpy as np
import pytest

from aita_allocators.core.random import CounterRandom, Stream


def test_a_robot_gets_the_same_draw_alone_or_in_a_batch() -> None:
    rng = CounterRandom(7)
    batch = rng.uniform(Stream.AITA, np.arange(100), step=12)[:, 0]
    alone = rng.uniform(Stream.AITA, np.array([42]), step=12)[0, 0]
    assert batch[42] == alone


def test_draws_differ_by_seed_stream_robot_and_step() -> None:
    a = CounterRandom(1)
    base = a.uniform(Stream.AITA, 3, 5)[0]
    assert base != CounterRandom(2).uniform(Stream.AITA, 3, 5)[0]
    assert base != a.uniform(Stream.FEEDBACK, 3, 5)[0]
    assert base != a.uniform(Stream.AITA, 4, 5)[0]
    assert base != a.uniform(Stream.AITA, 3, 6)[0]


def test_uniforms_are_uniform() -> None:
    u = CounterRandom(0).uniform(Stream.MODEL, np.arange(200_000), 0)[:, 0]
    assert 0.0 <= u.min() and u.max() < 1.0
    counts = np.histogram(u, bins=10, range=(0, 1))[0]
    assert np.all(np.abs(counts - 20_000) < 600)  # ~4 sigma
    assert abs(np.corrcoef(u[:-1], u[1:])[0, 1]) < 0.01


def test_integers_cover_their_range_evenly() -> None:
    k = CounterRandom(3).integers(Stream.RND_TASK, np.arange(30_000), 1, 3)[:, 0]
    assert set(np.unique(k)) == {0, 1, 2}
    assert np.all(np.abs(np.bincount(k) - 10_000) < 400)


def test_negative_seed_is_rejected() -> None:
    with pytest.raises(ValueError, match="seed"):
        CounterRandom(-1)


def test_the_compiled_scalar_draw_is_bit_identical_to_the_batched_one() -> None:
    from aita_allocators.core.random import uniform_at

    rng = CounterRandom(123)
    robots, step, other = np.array([0, 5, 77, 2**20]), 98_765, 41
    batch = rng.uniform(Stream.RADIO_LOSS, robots, step, 3, other=other)
    for row, robot in enumerate(robots):
        for index in range(3):
            assert uniform_at(rng.seed_key, int(Stream.RADIO_LOSS), int(robot), step, index, other) == batch[row, index]


@pytest.mark.parametrize("robots", [np.arange(5), np.array([3]), np.arange(1000) * 7, np.zeros(0, np.int64)])
@pytest.mark.parametrize("step", [0, 12_345, 2**31 + 5])
def test_the_compiled_batch_draw_gives_the_words_of_bits(robots: np.ndarray, step: int) -> None:
    rng = CounterRandom(7)
    for other in (0, 99):
        words = rng.bits(Stream.AITA, robots, step, 3, other)
        expected = (words >> np.uint64(11)).astype(np.float64) * (1.0 / 9007199254740992.0)
        drawn = rng.uniform(Stream.AITA, robots, step, 3, other)
        assert drawn.shape == expected.shape and (drawn == expected).all()
