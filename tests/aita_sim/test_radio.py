"""The radio medium's loss, range and capacity match their parameters."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aita_allocators.core.random import CounterRandom, Stream
from aita_sim.radio import Medium, RadioParams, _broadcast, _broadcast_by_cells, cell_size


def medium(p_noise=0.3, comm_range=13.0, seed=0, draws="pairs") -> Medium:
    return Medium(RadioParams(p_noise=p_noise, comm_range=comm_range, capacity=1, draws=draws), CounterRandom(seed))


def line(n, spacing):
    return np.stack([np.arange(n) * spacing, np.zeros(n)], axis=1)


@pytest.mark.parametrize("p_noise", [0.0, 0.3, 0.7, 0.99])
def test_loss_rate_matches_p_noise(p_noise) -> None:
    m, pos = medium(p_noise), line(40, 0.1)
    lost = sent = 0
    for step in range(50):
        c = m.broadcast(step, np.arange(40), pos, np.ones(40, bool)).counts
        lost, sent = lost + c.lost, sent + c.sent
        assert c.sent == c.lost + c.out_of_range + c.dropped_capacity + c.delivered
    assert sent == 50 * 40 * 39
    assert abs(lost / sent - p_noise) < 0.01


def test_each_robot_receives_at_most_one_packet_and_never_its_own() -> None:
    d = medium(0.0).broadcast(3, np.arange(10), line(10, 0.1), np.ones(10, bool))
    assert d.counts.delivered == 10 and d.counts.dropped_capacity == 10 * 9 - 10
    assert (d.packet != np.arange(10)).all() and (d.packet >= 0).all()


def test_range_cuts_by_true_distance() -> None:
    pos = line(5, 1.0)  # robots 1 m apart
    d = medium(0.0, comm_range=1.0).broadcast(0, np.arange(5), pos, np.ones(5, bool))
    assert d.counts.out_of_range == 5 * 4 - 8  # only neighbours 1 m apart hear each other
    for receiver, row in enumerate(d.packet):
        assert abs(int(row) - receiver) == 1


def test_the_capacity_pick_is_fair_across_senders() -> None:
    m, pos = medium(0.0), line(5, 0.1)
    got = np.zeros(5, int)
    for step in range(4000):
        got[m.broadcast(step, np.arange(5), pos, np.ones(5, bool)).packet[0]] += 1
    assert got[0] == 0 and np.all(np.abs(got[1:] - 1000) < 120)


def test_silent_robots_neither_send_nor_receive() -> None:
    listening = np.array([True, True, False, True])
    senders = np.array([0, 1, 3])
    d = medium(0.0).broadcast(0, senders, line(4, 0.1), listening)
    assert d.packet[2] == -1
    assert d.counts.sent == 3 * 3 - 3  # pairs among the three live robots


def test_delivery_does_not_depend_on_row_order() -> None:
    pos = np.random.default_rng(0).uniform(-3, 3, (12, 2))
    m = medium(0.3, comm_range=3.0)
    a = m.broadcast(5, np.arange(12), pos, np.ones(12, bool))
    order = np.random.default_rng(1).permutation(12)
    b = m.broadcast(5, order, pos, np.ones(12, bool))
    senders_a = np.where(a.packet >= 0, np.arange(12)[np.maximum(a.packet, 0)], -1)
    senders_b = np.where(b.packet >= 0, order[np.maximum(b.packet, 0)], -1)
    np.testing.assert_array_equal(senders_a, senders_b)


def test_caita_legs_are_lost_at_p_noise_each_and_keyed_by_robot() -> None:
    m, robots = medium(0.3), np.arange(20_000)
    reached, answered = m.round_trip(4, robots)
    assert abs(reached.mean() - 0.7) < 0.015
    assert abs(answered.mean() - 0.49) < 0.015
    assert not (answered & ~reached).any()
    # Each leg is the generator's draw for (robot, step) on its own stream, whoever else reports.
    np.testing.assert_array_equal(reached, m.rng.uniform(Stream.REPORT_LOSS, robots, 4)[:, 0] >= 0.3)
    np.testing.assert_array_equal(answered, reached & (m.rng.uniform(Stream.REPLY_LOSS, robots, 4)[:, 0] >= 0.3))
    some = robots[::7]
    np.testing.assert_array_equal(m.round_trip(4, some)[1], answered[::7])


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(2, 300), side=st.floats(1.0, 200.0),
       comm_range=st.sampled_from([0.0, 0.5, 3.0, 13.0, 40.0]), p_noise=st.sampled_from([0.0, 0.3, 1.0]))
def test_the_grid_of_cells_delivers_what_the_pass_over_every_pair_does(seed, n, side, comm_range, p_noise) -> None:
    """Senders sorted into cells: the same packet per receiver and the same counts as
    drawing every pair, whatever the density, range and loss."""
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, side, (n, 2))
    pos[rng.integers(0, n, n // 5)] = pos[0]  # robots on top of each other
    senders = np.sort(rng.choice(n, size=int(rng.integers(1, n + 1)), replace=False))
    receivers = np.flatnonzero(rng.random(n) < 0.9)
    args = (np.uint64(seed), 7, senders.astype(np.int64), receivers.astype(np.int64), pos, comm_range ** 2,
            p_noise, n)
    plain, plain_tally = _broadcast(*args)
    # Cells of half the range (what the medium takes), of the range, and wider than it.
    for width in (comm_range / 2, comm_range, max(comm_range, side / 7)):
        cell = width * (1 + 1e-6) + 1e-9
        by_cells, tally = _broadcast_by_cells(*args, cell)
        np.testing.assert_array_equal(by_cells, plain)
        np.testing.assert_array_equal(tally, plain_tally)


def test_a_large_sparse_swarm_goes_by_cells_and_hears_only_its_neighbours() -> None:
    """10,000 robots over 160 m x 110 m, range 13 m: the medium takes the grid and a receiver
    never gets a packet from beyond the range."""
    rng = np.random.default_rng(3)
    pos = rng.uniform(0, 1, (10_000, 2)) * [160.0, 110.0]
    assert cell_size(np.arange(10_000), pos, 13.0) > 13.0 / 2
    assert cell_size(np.arange(40), pos[:40] / 16, 13.0) == 0  # 40 robots in 10 m x 7 m: every pair
    d = medium(0.3, comm_range=13.0).broadcast(2, np.arange(10_000), pos, np.ones(10_000, bool))
    got = np.flatnonzero(d.packet >= 0)
    assert got.size > 9_900
    assert (np.hypot(*(pos[got] - pos[d.packet[got]]).T) <= 13.0).all()
    c = d.counts
    assert c.sent == 10_000 * 9_999 == c.lost + c.out_of_range + c.dropped_capacity + c.delivered
    assert 0.95 < c.out_of_range / c.sent < 0.99  # pi 13^2 / (160 x 110) of the pairs are in range


# ``draws: receivers``: each receiver draws its losses as a count and the packet it keeps.

@pytest.mark.parametrize("p_noise", [0.0, 0.3, 0.7, 1.0])
def test_receivers_draws_lose_at_p_noise(p_noise) -> None:
    m, pos = medium(p_noise, draws="receivers"), line(41, 0.1)  # 40 in range of each: an even count of coins
    lost = sent = delivered = 0
    for step in range(50):
        d = m.broadcast(step, np.arange(41), pos, np.ones(41, bool))
        c = d.counts
        assert c.sent == c.lost + c.out_of_range + c.dropped_capacity + c.delivered
        assert c.delivered == int((d.packet >= 0).sum())
        lost, sent, delivered = lost + c.lost, sent + c.sent, delivered + c.delivered
    assert sent == 50 * 41 * 40
    assert abs(lost / sent - p_noise) < 0.01
    assert delivered == (0 if p_noise == 1.0 else 50 * 41)


def test_receivers_draws_keep_each_sender_in_range_equally_often() -> None:
    m, pos = medium(0.5, draws="receivers"), line(6, 0.1)
    got = np.zeros(7, int)  # got[0]: nothing kept; got[1 + s]: sender s
    for step in range(6000):
        got[m.broadcast(step, np.arange(6), pos, np.ones(6, bool)).packet[0] + 1] += 1
    # Nothing reaches robot 0 when all five others are lost (1/32), else each as often.
    assert got[1] == 0 and abs(got[0] - 6000 / 32) < 60
    assert np.all(np.abs(got[2:] - (6000 - got[0]) / 5) < 110)


def test_receivers_draws_miss_everything_as_often_as_pair_draws() -> None:
    """Three senders in range at p_noise 0.5: nothing arrives in an eighth of the steps, and
    the counts agree on average with drawing every pair."""
    pos = line(4, 0.1)
    for draws in ("pairs", "receivers"):
        m = medium(0.5, draws=draws)
        missed = lost = 0
        for step in range(8000):
            d = m.broadcast(step, np.arange(4), pos, np.ones(4, bool))
            missed += int(d.packet[0] < 0)
            lost += d.counts.lost
        assert abs(missed / 8000 - 1 / 8) < 0.012, draws
        assert abs(lost / (8000 * 12) - 0.5) < 0.01, draws


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(2, 300), side=st.floats(1.0, 200.0),
       comm_range=st.sampled_from([0.0, 0.5, 3.0, 13.0, 40.0]), p_noise=st.sampled_from([0.0, 0.3, 1.0]))
def test_receivers_draws_count_the_range_as_pair_draws_and_keep_a_sender_in_it(seed, n, side, comm_range,
                                                                               p_noise) -> None:
    """Whatever the density, range and loss: the same senders out of range as drawing every
    pair, every kept packet from a sender in range, and the same deliveries however the
    step's rows are ordered."""
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, side, (n, 2))
    pos[rng.integers(0, n, n // 5)] = pos[0]  # robots on top of each other
    senders = np.sort(rng.choice(n, size=int(rng.integers(1, n + 1)), replace=False))
    listening = rng.random(n) < 0.9
    pairs = medium(p_noise, comm_range, seed).broadcast(7, senders, pos, listening)
    m = medium(p_noise, comm_range, seed, draws="receivers")
    d = m.broadcast(7, senders, pos, listening)
    assert (d.counts.sent, d.counts.out_of_range) == (pairs.counts.sent, pairs.counts.out_of_range)
    got = np.flatnonzero(d.packet >= 0)
    assert d.counts.delivered == got.size and not (d.packet[~listening] >= 0).any()
    kept = senders[d.packet[got]]
    assert (kept != got).all() and (np.hypot(*(pos[got] - pos[kept]).T) <= comm_range).all()
    if p_noise == 0.0:  # everyone with a sender in range gets one
        np.testing.assert_array_equal(d.packet >= 0, pairs.packet >= 0)
    order = rng.permutation(senders.shape[0])
    shuffled = m.broadcast(7, senders[order], pos, listening)
    np.testing.assert_array_equal(np.where(shuffled.packet >= 0, senders[order][shuffled.packet], -1),
                                  np.where(d.packet >= 0, senders[d.packet], -1))


def test_receivers_draws_are_other_draws_than_pair_draws() -> None:
    """The same distribution, not the same draws: over a few steps some receiver keeps
    another packet (so a run with ``receivers`` is a run of its own)."""
    pos = np.random.default_rng(0).uniform(0, 5, (30, 2))
    a, b = medium(0.3), medium(0.3, draws="receivers")
    differ = [not np.array_equal(a.broadcast(k, np.arange(30), pos, np.ones(30, bool)).packet,
                                 b.broadcast(k, np.arange(30), pos, np.ones(30, bool)).packet) for k in range(5)]
    assert all(differ)
