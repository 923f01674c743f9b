"""DAITA: belief from gossip, AITA on the belief, robots never switch while carrying."""
from __future__ import annotations

import numpy as np

from aita_allocators.core.interface import Inbox
from aita_allocators.core.vocabulary import State


def run_swarm(alloc, observe, robots: int, steps: int, carrying=None, drop_packets: float = 0.0):
    ids = np.arange(robots)
    state = alloc.initial_state(ids)
    rng = np.random.default_rng(0)
    decision = None
    for step in range(steps):
        packets = alloc.packets(state)
        partner = (ids + rng.integers(1, robots, robots)) % robots
        partner[rng.uniform(size=robots) < drop_packets] = -1
        carry = None if carrying is None else carrying(step, decision)
        state, decision = alloc.step(state, observe(step, ids, carrying=carry, inbox=Inbox(partner, packets)))
    return state, decision


def test_daita_settles_near_the_demand_under_gossip(make_allocator, observe) -> None:
    alloc = make_allocator("daita", 40, demand=(10.0, 5.0, 3.0))
    counts = []

    def watch(step, decision):
        if decision is not None and step >= 200:
            working = decision.state >= State.TEMP_WORKER
            counts.append(np.bincount(decision.task[working], minlength=3))
        return None

    run_swarm(alloc, observe, 40, 400, carrying=watch)
    mean = np.mean(counts, axis=0)
    assert np.all(np.abs(mean - np.array([10, 5, 3])) <= 1.5), mean


def test_daita_rounds_every_step_overshoots(make_allocator, observe) -> None:
    # Why round_period exists: acting every step on gossip that is a few steps old
    # makes the swarm swing far past the demand.
    alloc = make_allocator("daita", 40, demand=(10.0, 5.0, 3.0), round_period=1)
    totals = []

    def watch(step, decision):
        if decision is not None and step >= 200:
            totals.append(int((decision.state >= State.TEMP_WORKER).sum()))
        return None

    run_swarm(alloc, observe, 40, 400, carrying=watch)
    assert max(totals) - min(totals) >= 15


def test_daita_belief_equals_truth_once_everyone_has_been_heard(make_allocator, observe) -> None:
    alloc = make_allocator("daita", 10, demand=(10.0, 0.0, 0.0))
    ids = np.arange(10)
    state = alloc.initial_state(ids)
    work = np.zeros((10, 3), np.uint32)
    work[3] = (2, 0, 0)  # robot 3 has foraged two resources
    for step in range(60):
        partner = (ids + 1 + step % 9) % 10
        state, decision = alloc.step(state, observe(step, ids, work=work, inbox=Inbox(partner, alloc.packets(state))))
    np.testing.assert_array_equal(decision.demand_belief, np.tile([8.0, 2.0, 0.0], (10, 1)))


def test_daita_never_changes_task_while_carrying(make_allocator, observe) -> None:
    alloc = make_allocator("daita", 20, demand=(5.0, 5.0, 5.0))
    seen = {}

    def carrying(step, decision):
        carry = np.zeros(20, bool)
        if step >= 50:
            carry[:10] = True
            if decision is not None and 0 not in seen:
                seen[0] = decision.task[:10].copy(), decision.state[:10].copy()
        return carry

    _, decision = run_swarm(alloc, observe, 20, 150, carrying=carrying)
    task, state = seen[0]
    np.testing.assert_array_equal(decision.task[:10], task)
    np.testing.assert_array_equal(decision.state[:10], state)


def test_same_seed_same_run_different_seed_different_run(make_allocator, observe) -> None:
    def final(seed):
        _, d = run_swarm(make_allocator("daita", 30, seed=seed, demand=(8.0, 4.0, 2.0)), observe, 30, 60)
        return d.task.tobytes() + d.state.tobytes()

    assert final(1) == final(1)
    assert final(1) != final(2)
