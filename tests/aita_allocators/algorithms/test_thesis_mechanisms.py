"""The thesis program's allocator mechanisms, each on its own: uncapped potentials, GTA that is
never idle, DAITA's own-status messages with their acceptance window and forgetting time, CAITA's
walk-home timer counted from the last attempt, PSI's forager start and its age moving while
carrying, and a per-allocator gone_after."""
from __future__ import annotations

import numpy as np

from aita_allocators.core.aita import AitaState, aita_round
from aita_allocators.core.interface import Inbox, NestReply, OwnStatus
from aita_allocators.core.typed_config import build
from aita_allocators.core.vocabulary import State


def test_uncapped_potentials_grow_past_three_and_stay_candidates(default_config) -> None:
    from aita_allocators.core.aita import AitaParams

    def params(rule: str, p_join: float) -> AitaParams:
        return build(AitaParams, {**default_config["aita"], "potential_rule": rule, "p_join": p_join}, "aita")

    def potentials(rule: str) -> tuple[int, bool]:
        state = AitaState.initial(1, 3)
        lack = np.array([[True, False, False]])
        for _ in range(5):
            state = aita_round(state, lack, np.ones(1), np.zeros(1), np.zeros(1), params(rule, 0.0))
        joined = aita_round(state, lack, np.zeros(1), np.zeros(1), np.zeros(1), params(rule, 1.0))
        return int(state.potential[0, 0]), joined.state[0] == State.TEMP_WORKER

    assert potentials("uncapped") == (5, True)  # 5 lacks: 5, still a candidate at >= 3
    assert potentials("corrected") == (3, True)
    assert potentials("paper_literal") == (7, False)  # stuck above 3: never a candidate again


def test_gta_never_idle_takes_the_most_demanded_task_even_with_nothing_left(make_allocator, observe) -> None:
    ids = np.arange(4)
    for never_idle, expected in ((False, -1), (True, 0)):
        alloc = make_allocator("gta", 4, demand=(0.0, 0.0, 0.0), variant="herd", never_idle=never_idle)
        state = alloc.initial_state(ids)
        _, decision = alloc.step(state, observe(0, ids))
        assert (decision.task == expected).all()  # ties go to foraging


def own_status_daita(make_allocator, roster: int, **kw):
    return make_allocator("daita", roster, gossip="own_status", accept_window=40, round_period=1, **kw)


def test_own_status_packets_carry_only_the_senders_entry(make_allocator, observe) -> None:
    alloc = own_status_daita(make_allocator, 5)
    ids = np.arange(5)
    state = alloc.initial_state(ids)
    for step in range(3):  # tables fill up from what the others say of themselves
        state, _ = alloc.step(state, observe(step, ids, work=np.full((5, 3), step, np.uint32),
                                             inbox=Inbox((ids + 1) % 5, alloc.packets(state))))
    packets = alloc.packets(state)
    assert isinstance(packets, OwnStatus) and (packets.sender == ids).all()
    assert (packets.heard == 2).all() and (packets.work == 2).all()
    tables = packets.tables(5)
    rows = np.arange(5)
    others = np.ones((5, 5), bool)
    others[rows, ids] = False
    assert (tables.heard[others] == -1).all() and (tables.work[others] == 0).all()
    assert (tables.heard[rows, ids] == 2).all() and (OwnStatus.of(tables).work == packets.work).all()


def test_a_receiver_refuses_a_second_packet_from_the_same_sender_within_its_window(make_allocator, observe) -> None:
    roster = 10
    alloc = own_status_daita(make_allocator, roster)
    ids = np.arange(roster)
    state = alloc.initial_state(ids)
    sender = np.full(roster, 3)  # everyone hears robot 3 every step
    sender[3] = 4
    heard_at: list[int] = []
    for step in range(200):
        work = np.full((roster, 3), step, np.uint32)  # robot 3's work changes every step
        state, _ = alloc.step(state, observe(step, ids, work=work, inbox=Inbox(sender, alloc.packets(state))))
        if not heard_at or state.memory.heard[0, 3] != heard_at[-1]:
            heard_at.append(int(state.memory.heard[0, 3]))
    gaps = np.diff([h for h in heard_at if h >= 0])
    # Robot 0 took robot 3's news at step 0, then only after each window of 40 .. 40 + N steps.
    assert heard_at[0] == -1 or heard_at[1] == 0
    assert gaps.size >= 3 and (gaps >= 40).all() and (gaps <= 40 + roster + 1).all()


def test_a_sender_not_heard_for_gone_after_steps_no_longer_counts(make_allocator, observe) -> None:
    alloc = own_status_daita(make_allocator, 2, gone_after=150, demand=(1.0, 0.0, 0.0))
    ids = np.arange(2)
    state = alloc.initial_state(ids)
    state, _ = alloc.step(state, observe(0, ids))  # each notes itself, then hears the other
    # Robot 1 says it works (a core worker on foraging) at step 0; robot 0 hears it at step 1.
    said = alloc.packets(state)
    said.task[1], said.state[1] = 0, State.CORE_WORKER
    state, _ = alloc.step(state, observe(1, ids, inbox=Inbox(np.array([1, -1]), said)))
    assert state.memory.heard[0, 1] == 0 and state.memory.task[0, 1] == 0
    mine = int(state.memory.task[0, 0] == 0 and state.memory.state[0, 0] >= State.TEMP_WORKER)
    # It counts in robot 0's supply until 150 steps after it was last heard of.
    assert state.memory.supply(150, 150)[0, 0] == 1 + mine
    assert state.memory.supply(151, 150)[0, 0] == mine


def test_rounds_while_carrying_let_a_carrier_change_its_aita_state(make_allocator, observe) -> None:
    ids = np.arange(1)
    for included, changes in ((False, False), (True, True)):
        alloc = make_allocator("daita", 1, round_period=1, rounds_while_carrying=included, demand=(5.0, 0.0, 0.0))
        state = alloc.initial_state(ids)
        for step in range(6):  # lack on foraging: a round would make it join
            state, _ = alloc.step(state, observe(step, ids, carrying=[True]))
        assert (state.aita.state[0] != State.RESTING) == changes


def test_caita_counts_its_walk_home_timer_from_the_last_attempt(make_allocator, observe) -> None:
    ids = np.arange(1)
    for timer_from, home_at in (("contact", 600), ("attempt", 700)):
        alloc = make_allocator("caita", 1, timer_from=timer_from, report_interval=1)
        state = alloc.initial_state(ids)
        # At step 100 it reports from home; no reply ever comes back.
        state, decision = alloc.step(state, observe(100, ids, in_dump=[True]))
        assert decision.report[0]
        walks = []
        for step in (599, 600, 699, 700):
            _, d = alloc.step(state, observe(step, ids, reply=NestReply.nothing(1)))
            walks.append(bool(d.go_home[0]))
        assert walks == [False, home_at == 600, home_at == 600, True]


def test_psi_thesis_start_and_an_age_that_moves_while_carrying(make_allocator, observe) -> None:
    ids = np.arange(6)
    for moves in (False, True):
        alloc = make_allocator("psi", 6, start="forager", moves_while_carrying=moves)
        state = alloc.initial_state(ids)
        assert (state.x == 2.0).all() and (state.x_low == 1.0).all() and (state.x_high == 511.0).all()
        assert (alloc.labels(state)[0] == 0).all()  # all foragers
        state, _ = alloc.step(state, observe(0, ids, carrying=np.ones(6, bool), inbox=Inbox.nothing(6, 6, 1)))
        assert (state.x != 2.0).any() == moves


def test_an_allocator_may_set_its_own_gone_after(experiment) -> None:
    assert experiment().run.gone_after == 2000
    assert experiment("allocators.daita.gone_after=150").run.gone_after == 150
    assert experiment("allocators.caita.gone_after=150").run.gone_after == 2000  # not the running allocator
