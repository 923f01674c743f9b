"""AITA transitions, one by one, and invariants under random feedback (hypothesis)."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aita_allocators.core.aita import AitaState, aita_round, aita_step
from aita_allocators.core.random import CounterRandom
from aita_allocators.core.vocabulary import NO_TASK, State

LACK = np.array([[True, True, True]])
OVER = np.array([[False, False, False]])
NEVER, ALWAYS = np.array([0.99]), np.array([0.0])


def one(state: State, task: int = NO_TASK, rho=(0, 0, 0)) -> AitaState:
    return AitaState(np.array([state], np.int8), np.array([task], np.int8), np.array([rho], np.int16))


def round_(s: AitaState, lack, params, join=NEVER, choice=None, reserve=NEVER) -> AitaState:
    choice = np.array([0.0]) if choice is None else choice
    return aita_round(s, np.asarray(lack), join, choice, reserve, params)


def test_a_task_becomes_a_candidate_on_exactly_the_third_consecutive_lack(aita_params) -> None:
    s = one(State.RESTING)
    lack_first = np.array([[True, False, False]])
    for expected in (1, 2, 3):
        s = round_(s, lack_first, aita_params)
        assert s.potential[0, 0] == expected
        assert s.state[0] == State.RESTING  # the join coin never comes up
    # With the coin up, the robot joins on the round its potential is 3 ...
    fresh = one(State.RESTING, rho=(2, 0, 0))
    joined = round_(fresh, lack_first, aita_params, join=ALWAYS)
    assert joined.state[0] == State.TEMP_WORKER and joined.task[0] == 0
    # ... and not before.
    early = round_(one(State.RESTING, rho=(1, 0, 0)), lack_first, aita_params, join=ALWAYS)
    assert early.state[0] == State.RESTING and early.potential[0, 0] == 2


def test_an_unpicked_candidate_stays_a_candidate_while_lack_persists(aita_params) -> None:
    s = one(State.RESTING, rho=(3, 3, 0))
    for _ in range(10):
        s = round_(s, LACK, aita_params)
        assert s.potential[0, 0] == 3 and s.potential[0, 1] == 3
    joined = round_(s, LACK, aita_params, join=ALWAYS)
    assert joined.state[0] == State.TEMP_WORKER


def test_potentials_stay_between_0_and_3(aita_params) -> None:
    s = one(State.RESTING)
    for _ in range(50):
        s = round_(s, LACK, aita_params)
        assert 0 <= s.potential.min() and s.potential.max() <= 3


def test_one_overload_resets_the_potential(aita_params) -> None:
    s = one(State.RESTING, rho=(3, 2, 1))
    s = round_(s, np.array([[False, True, False]]), aita_params)
    assert list(s.potential[0]) == [0, 3, 0]


def test_joining_resets_every_potential(aita_params) -> None:
    s = round_(one(State.RESTING, rho=(3, 2, 3)), LACK, aita_params, join=ALWAYS, choice=np.array([0.99]))
    assert s.state[0] == State.TEMP_WORKER
    assert s.task[0] == 2  # the last of the candidates {0, 2}
    assert list(s.potential[0]) == [0, 0, 0]


def test_the_candidate_choice_is_uniform_over_candidates(aita_params) -> None:
    picks = [int(round_(one(State.RESTING, rho=(3, 0, 3)), LACK, aita_params, join=ALWAYS,
                        choice=np.array([u])).task[0]) for u in (0.0, 0.49, 0.5, 0.99)]
    assert picks == [0, 0, 2, 2]


@pytest.mark.parametrize("start, lack, reserve, expected", [
    (State.TEMP_WORKER, False, NEVER, State.FIRST_RESERVE),
    (State.TEMP_WORKER, True, NEVER, State.CORE_WORKER),
    (State.CORE_WORKER, False, NEVER, State.TEMP_WORKER),
    (State.CORE_WORKER, True, NEVER, State.CORE_WORKER),
    (State.FIRST_RESERVE, False, NEVER, State.RESTING),
    (State.FIRST_RESERVE, True, ALWAYS, State.TEMP_WORKER),
    (State.FIRST_RESERVE, True, NEVER, State.SECOND_RESERVE),
    (State.SECOND_RESERVE, False, NEVER, State.RESTING),
    (State.SECOND_RESERVE, True, NEVER, State.TEMP_WORKER),
])
def test_worker_and_reserve_transitions(aita_params, start, lack, reserve, expected) -> None:
    # Feedback on the robot's own task (1) decides; the other tasks say the opposite.
    feedback = np.array([[not lack, lack, not lack]])
    s = round_(one(start, task=1), feedback, aita_params, reserve=reserve)
    assert s.state[0] == expected
    assert s.task[0] == (NO_TASK if expected == State.RESTING else 1)


def test_the_printed_rule_gets_a_robot_stuck(aita_params) -> None:
    literal = replace(aita_params, potential_rule="paper_literal")
    s = round_(one(State.RESTING), LACK, literal)
    assert list(s.potential[0]) == [3, 3, 3]  # max(0 + 1, 3): a candidate at the first lack
    s = round_(s, LACK, literal)  # the coin failed once ...
    assert s.potential.min() == 4
    stuck = round_(s, LACK, literal, join=ALWAYS)  # ... and now it can never join while lack lasts
    assert stuck.state[0] == State.RESTING


def test_inactive_robots_do_not_change(aita_params) -> None:
    s = one(State.TEMP_WORKER, task=0)
    frozen = aita_round(s, OVER, NEVER, NEVER, NEVER, aita_params, active=np.array([False]))
    assert frozen.state[0] == State.TEMP_WORKER and frozen.task[0] == 0


feedback_sequences = st.lists(st.lists(st.booleans(), min_size=3, max_size=3), min_size=1, max_size=60)


@settings(max_examples=150, deadline=None)
@given(feedback_sequences, st.lists(st.booleans(), min_size=60, max_size=60), st.integers(0, 2**31))
def test_random_feedback_keeps_states_and_potentials_valid(aita_params, sequence, carrying, seed) -> None:
    rng = CounterRandom(seed)
    ids = np.arange(4)
    s = AitaState.initial(4, 3)
    for step, feedback in enumerate(sequence):
        carry = np.array([carrying[step]] * 4)
        before = s.copy()
        deficit = np.where(np.array([feedback] * 4), 1.0, -1.0)
        s = aita_step(s, deficit, ids, step, rng, aita_params, active=~carry)
        assert ((0 <= s.state) & (s.state <= State.CORE_WORKER)).all()
        assert ((0 <= s.potential) & (s.potential <= 3)).all()
        assert ((s.task >= NO_TASK) & (s.task <= 2)).all()
        # Only RESTING robots have no task; every other state remembers one.
        assert ((s.state == State.RESTING) | (s.task >= 0)).all()
        if carry[0]:
            np.testing.assert_array_equal(s.task, before.task)
            np.testing.assert_array_equal(s.state, before.state)


@settings(max_examples=50, deadline=None)
@given(feedback_sequences, st.integers(0, 2**31))
def test_same_seed_same_trajectory(aita_params, sequence, seed) -> None:
    def trajectory() -> list[tuple]:
        rng, s, out = CounterRandom(seed), AitaState.initial(5, 3), []
        for step, feedback in enumerate(sequence):
            deficit = np.where(np.array([feedback] * 5), 1.0, -1.0)
            s = aita_step(s, deficit, np.arange(5), step, rng, aita_params)
            out.append((s.state.tobytes(), s.task.tobytes(), s.potential.tobytes()))
        return out

    assert trajectory() == trajectory()


def _vectorised_round(current: AitaState, lack, u_join, u_choice, u_reserve, params, active) -> AitaState:
    """Algorithm 1 as array operations over the batch: the reference the compiled round must equal."""
    from aita_allocators.core.aita import POTENTIAL_CEILING

    state, task, rho = current.state, current.task, current.potential
    top, rule = params.potential_max, params.potential_rule
    new_state, new_task, new_rho = state.copy(), task.copy(), rho.copy()
    lack_own = lack[np.arange(state.shape[0]), np.clip(task, 0, None).astype(np.intp)]
    resting = state == State.RESTING
    grown = np.minimum(rho + 1, top) if rule == "corrected" else np.minimum(
        np.maximum(rho + 1, top) if rule == "paper_literal" else rho + 1, POTENTIAL_CEILING)
    rho_resting = np.where(lack, grown, 0).astype(rho.dtype)
    candidates = rho_resting >= top if rule == "uncapped" else rho_resting == top
    n = candidates.sum(axis=1)
    join = resting & (n > 0) & (u_join < params.p_join)
    k = np.minimum((u_choice * n).astype(np.int64), np.maximum(n - 1, 0))
    chosen = np.argmax(np.cumsum(candidates, axis=1) > k[:, None], axis=1)
    new_rho[resting] = rho_resting[resting]
    new_rho[join] = 0
    new_task[join] = chosen[join]
    new_state[join] = State.TEMP_WORKER
    for s, on_lack, otherwise in ((State.TEMP_WORKER, State.CORE_WORKER, State.FIRST_RESERVE),
                                  (State.CORE_WORKER, State.CORE_WORKER, State.TEMP_WORKER),
                                  (State.SECOND_RESERVE, State.TEMP_WORKER, State.RESTING)):
        rows = state == s
        new_state[rows] = np.where(lack_own[rows], on_lack, otherwise)
    first = state == State.FIRST_RESERVE
    first_next = np.where(u_reserve < params.p_reserve_to_temp, State.TEMP_WORKER, State.SECOND_RESERVE)
    new_state[first] = np.where(lack_own[first], first_next[first], State.RESTING)
    new_task[(new_state == State.RESTING) & ~resting] = NO_TASK
    frozen = ~active
    new_state[frozen], new_task[frozen], new_rho[frozen] = state[frozen], task[frozen], rho[frozen]
    return AitaState(new_state, new_task, new_rho)


@pytest.mark.parametrize("rule", ["corrected", "paper_literal", "uncapped"])
def test_the_compiled_round_equals_the_vectorised_algorithm(aita_params, rule) -> None:
    params = replace(aita_params, potential_rule=rule)
    rng = np.random.default_rng(5)
    for _ in range(200):
        batch = int(rng.integers(1, 30))
        states = rng.integers(0, 5, batch).astype(np.int8)
        tasks = np.where(states == State.RESTING, NO_TASK, rng.integers(0, 3, batch)).astype(np.int8)
        current = AitaState(states, tasks,
                            rng.integers(0, 6 if rule != "corrected" else 4, (batch, 3)).astype(np.int16))
        lack = rng.random((batch, 3)) < 0.6
        coins = rng.random((3, batch))
        active = rng.random(batch) < 0.8
        got = aita_round(current, lack, coins[0], coins[1], coins[2], params, active)
        want = _vectorised_round(current, lack, coins[0], coins[1], coins[2], params, active)
        for name in ("state", "task", "potential"):
            np.testing.assert_array_equal(getattr(got, name), getattr(want, name), err_msg=name)
            assert getattr(got, name).dtype == getattr(want, name).dtype


@pytest.mark.parametrize("kind", ["exact", "threshold"])
@pytest.mark.parametrize("lack_at_zero", [False, True])
def test_the_compiled_step_draws_and_decides_as_the_feedback_and_the_round(aita_params, kind, lack_at_zero) -> None:
    """aita_step's one compiled call equals its parts: keyed draws, feedback, round."""
    from aita_allocators.core.feedback import lack as feedback_lack
    from aita_allocators.core.random import Stream

    params = replace(aita_params, feedback=replace(aita_params.feedback, kind=kind, lack_at_zero=lack_at_zero,
                                                   gamma=1.0))
    rng, draws = CounterRandom(11), np.random.default_rng(3)
    for step in range(150):
        batch = int(draws.integers(1, 25))
        robots = draws.choice(1000, batch, replace=False)
        states = draws.integers(0, 5, batch).astype(np.int8)
        current = AitaState(states, np.where(states == State.RESTING, NO_TASK, draws.integers(0, 3, batch)).astype(
            np.int8), draws.integers(0, 4, (batch, 3)).astype(np.int16))
        # Deficits on and around the thresholds, and unknown ones (NaN: no belief yet).
        deficit = draws.choice([-2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 3.0, np.nan], (batch, 3))
        active = draws.random(batch) < 0.8
        got = aita_step(current, deficit, robots, step, rng, params, active)
        u = rng.uniform(Stream.FEEDBACK, robots, step, 3) if kind != "exact" else None
        coins = rng.uniform(Stream.AITA, robots, step, 3)
        want = aita_round(current, feedback_lack(deficit, params.feedback, u), coins[:, 0], coins[:, 1], coins[:, 2],
                          params, active)
        for name in ("state", "task", "potential"):
            np.testing.assert_array_equal(getattr(got, name), getattr(want, name), err_msg=name)
