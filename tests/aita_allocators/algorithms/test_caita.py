"""CAITA: robots report home, the centre answers; losses, gone robots and rejoining."""
from __future__ import annotations

import numpy as np

from aita_allocators.algorithms.information_centre import InformationCentre, Reports
from aita_allocators.core.interface import NestReply
from aita_allocators.core.vocabulary import State


def centre_for(alloc) -> InformationCentre:
    return InformationCentre(alloc.params, alloc.context)


def reports_of(step, ids, decision, work, carrying=None) -> Reports:
    ids = np.asarray(ids)
    return Reports(step=step, robot_ids=ids, task=decision.task[ids], state=decision.state[ids],
                   potential=decision.potential[ids], work=work[ids],
                   carrying=np.zeros(ids.size, bool) if carrying is None else carrying)


def loop(alloc, observe, robots, steps, lose_reports=0.0, lose_replies=0.0, in_dump=True, work=None, seed=0):
    """Every robot home: report when allowed, lose legs at random."""
    rng = np.random.default_rng(seed)
    ids = np.arange(robots)
    information_centre = centre_for(alloc)
    state = alloc.initial_state(ids)
    reply = NestReply.nothing(robots)
    work = np.zeros((robots, 3), np.uint32) if work is None else work
    decision = None
    loop.history = []
    for step in range(steps):
        state, decision = alloc.step(state, observe(step, ids, in_dump=np.full(robots, in_dump), work=work,
                                                     reply=reply))
        working = decision.state >= State.TEMP_WORKER
        loop.history.append(np.bincount(decision.task[working], minlength=3))
        reply = NestReply.nothing(robots)
        sent = np.flatnonzero(decision.report & (rng.uniform(size=robots) >= lose_reports))
        if sent.size:
            answer = information_centre.handle(reports_of(step, sent, decision, work))
            back = rng.uniform(size=sent.size) >= lose_replies
            got = sent[back]
            reply.delivered[got] = True
            reply.task[got], reply.state[got], reply.potential[got] = (answer.task[back], answer.state[back],
                                                                     answer.potential[back])
    return information_centre, state, decision


def test_caita_allocates_the_demand_through_the_nest(make_allocator, observe) -> None:
    alloc = make_allocator("caita", 30, demand=(6.0, 4.0, 2.0), report_interval=1)
    information_centre, _, decision = loop(alloc, observe, 30, 300)
    working = decision.state >= State.TEMP_WORKER
    counts = np.bincount(decision.task[working], minlength=3)
    assert np.all(np.abs(counts - np.array([6, 4, 2])) <= 1), counts
    view = information_centre.view(300)
    np.testing.assert_array_equal(view.demand, [6.0, 4.0, 2.0])


def test_caita_still_allocates_when_half_the_legs_are_lost(make_allocator, observe) -> None:
    alloc = make_allocator("caita", 30, demand=(6.0, 4.0, 2.0), report_interval=1)
    loop(alloc, observe, 30, 600, lose_reports=0.5, lose_replies=0.5)
    counts = np.mean(loop.history[-300:], axis=0)
    assert np.all(np.abs(counts - np.array([6, 4, 2])) <= 1.5), counts


def test_a_lost_reply_leaves_the_robot_on_its_last_assignment(make_allocator, observe) -> None:
    alloc = make_allocator("caita", 5, demand=(6.0, 4.0, 2.0), report_interval=1)
    _, _, decision = loop(alloc, observe, 5, 50, lose_replies=1.0)
    assert (decision.state == State.RESTING).all()  # never heard back: still the initial assignment


def test_robots_away_from_home_walk_back_after_report_period(make_allocator, observe) -> None:
    alloc = make_allocator("caita", 2, report_period=600)
    ids = np.arange(2)
    state = alloc.initial_state(ids)
    state, d = alloc.step(state, observe(599, ids))
    assert not d.go_home.any() and not d.report.any()  # not home: cannot report
    state, d = alloc.step(state, observe(600, ids, carrying=[False, True]))
    assert list(d.go_home) == [True, False]  # the carrier drops first


def test_report_work_is_counted_once_even_if_reported_twice(make_allocator) -> None:
    alloc = make_allocator("caita", 3, demand=(10.0, 0.0, 0.0))
    information_centre = centre_for(alloc)
    one = Reports(step=1, robot_ids=np.array([0]), task=np.array([0], np.int8),
                  state=np.array([State.CORE_WORKER], np.int8), potential=np.zeros((1, 3), np.int16),
                  work=np.array([[3, 0, 0]], np.uint32), carrying=np.array([False]))
    information_centre.handle(one)
    information_centre.handle(Reports(**{**one.__dict__, "step": 2}))  # same counters again, next step
    assert list(information_centre.view(3).demand) == [7.0, 3.0, 0.0]


def test_silent_robots_are_gone_and_return_when_they_report(make_allocator) -> None:
    alloc = make_allocator("caita", 2, demand=(10.0, 0.0, 0.0), gone_after=100)
    information_centre = centre_for(alloc)

    def report(step):
        return Reports(step=step, robot_ids=np.array([1]), task=np.array([0], np.int8),
                       state=np.array([State.CORE_WORKER], np.int8), potential=np.zeros((1, 3), np.int16),
                       work=np.zeros((1, 3), np.uint32), carrying=np.array([True]))

    information_centre.handle(report(10))
    assert information_centre.view(11).supply[0] == 1
    assert information_centre.view(111).supply[0] == 0 and information_centre.view(111).gone[1]
    information_centre.handle(report(500))
    assert information_centre.view(501).supply[0] == 1 and not information_centre.view(501).gone[1]


def test_the_order_of_one_steps_reports_does_not_change_the_answers(make_allocator) -> None:
    def answers(order):
        alloc = make_allocator("caita", 6, demand=(3.0, 2.0, 1.0))
        information_centre = centre_for(alloc)
        out = {}
        for step in range(1, 8):
            for robot in order:
                r = Reports(step=step, robot_ids=np.array([robot]), task=np.array([-1], np.int8),
                            state=np.array([State.RESTING], np.int8), potential=np.full((1, 3), 2, np.int16),
                            work=np.zeros((1, 3), np.uint32), carrying=np.array([False]))
                reply = information_centre.handle(r)
                out[(step, robot)] = (int(reply.task[0]), int(reply.state[0]))
        return out

    assert answers([0, 1, 2, 3, 4, 5]) == answers([5, 3, 1, 0, 2, 4])


def test_the_compiled_answer_is_the_answer_of_its_parts(make_allocator) -> None:
    """The centre's one compiled call (views, keyed AITA step, staging) answers as its
    parts called one by one do, over random reports with carrying, gone robots and work."""
    for feedback in ("exact", "threshold"):
        alloc = make_allocator("caita", 12, demand=(6.0, 4.0, 2.0), gone_after=30)
        alloc.params.aita.feedback.__dict__["kind"] = feedback  # frozen dataclass: a test-only switch
        fused, parts = centre_for(alloc), centre_for(alloc)
        assert fused._compiled is not None and fused._compiled[0] == ("exact", "threshold").index(feedback)
        parts._compiled = None  # the Python path: _judged_views, aita_step, _stage
        rng = np.random.default_rng(7)
        work = np.zeros((12, 3), np.uint32)
        for step in range(1, 200):
            ids = np.sort(rng.choice(12, size=rng.integers(0, 6), replace=False))
            work[ids] += rng.integers(0, 2, size=(ids.size, 3)).astype(np.uint32)
            r = Reports(step=step, robot_ids=ids, task=rng.integers(-1, 3, ids.size).astype(np.int8),
                        state=rng.integers(0, 5, ids.size).astype(np.int8),
                        potential=rng.integers(0, 4, (ids.size, 3)).astype(np.int16), work=work[ids].copy(),
                        carrying=rng.uniform(size=ids.size) < 0.3)
            a, b = fused.handle(r), parts.handle(r)
            for name in ("task", "state", "potential", "demand"):
                assert np.array_equal(getattr(a, name), getattr(b, name)), (feedback, step, name)
                assert getattr(a, name).dtype == getattr(b, name).dtype
            assert np.array_equal(fused.view(step).supply, parts.view(step).supply)
