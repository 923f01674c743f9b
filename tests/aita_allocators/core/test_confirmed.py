"""Confirmed feedback: two agreeing samples act like AITA, disagreeing ones change nothing."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from aita_allocators.core.aita import AitaState, aita_step
from aita_allocators.core.confirmed import confirmed_step
from aita_allocators.core.random import CounterRandom

STATES = st.integers(0, 4)


def state_of(rows: list[tuple[int, int, int]]) -> AitaState:
    state = np.array([r[0] for r in rows], np.int8)
    task = np.array([r[1] if r[0] else -1 for r in rows], np.int8)
    rho = np.array([[r[2]] * 3 for r in rows], np.int16)
    return AitaState(state, task, rho)


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(STATES, st.integers(0, 2), st.integers(0, 3)), min_size=1, max_size=12),
       st.integers(0, 10_000), st.integers(0, 2**16))
def test_agreeing_samples_give_aita_and_disagreeing_ones_hold(aita_params, rows, step, seed) -> None:
    current = state_of(rows)
    robots = np.arange(len(rows))
    rng = CounterRandom(seed)
    deficit = np.random.default_rng(seed).integers(-3, 4, (len(rows), 3)).astype(float)
    lack = deficit > 0  # exact feedback (the shared default)
    active = np.ones(len(rows), bool)
    agreed, samples = confirmed_step(current.copy(), lack.copy(), deficit, robots, step, rng, aita_params, active)
    plain = aita_step(current.copy(), deficit, robots, step, rng, aita_params, active)
    assert (agreed.state == plain.state).all() and (agreed.task == plain.task).all()
    assert (agreed.potential == plain.potential).all() and (samples == lack).all()
    held, _ = confirmed_step(current.copy(), ~lack, deficit, robots, step, rng, aita_params, active)
    assert (held.state == current.state).all() and (held.task == current.task).all()
    assert (held.potential == current.potential).all()


