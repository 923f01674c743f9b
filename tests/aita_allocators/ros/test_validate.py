"""Validators never raise, accept what the system itself sends, and reject forgeries."""
from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from aita_allocators.ros.validate import (
    assignment_problem,
    delivery_problem,
    report_problem,
    sensing_problem,
    snapshot_problem,
    status_problem,
)
from aita_msgs.msg import RadioDelivery, RobotStatus, WorldSensing
from aita_msgs.srv import Report

ROSTER = 10


def good_status(step: int = 5) -> RobotStatus:
    msg = RobotStatus(step=step, robot_id=3, live=True, task=1, state=4)
    msg.known_ids, msg.known_tasks, msg.known_states = [3, 4], [1, -1], [4, 0]
    msg.known_work, msg.known_heard_step = [1, 0, 0, 2, 0, 0], [5, 2]
    return msg


def good_sensing(roster: int = ROSTER) -> WorldSensing:
    return WorldSensing(step=5, live=[True] * roster, carrying=[False] * roster, area=[0] * roster,
                        x=[0.0] * roster, y=[0.0] * roster, theta=[0.0] * roster, work_done=[0] * (3 * roster))


def test_what_the_system_sends_is_accepted() -> None:
    assert status_problem(good_status(), ROSTER) is None
    assert assignment_problem(RobotStatus(step=7, robot_id=9, task=-1, state=0), ROSTER, 7) is None
    assert report_problem(Report.Request(step=7, robot_id=0, task=2, state=3), ROSTER, 7) is None
    assert sensing_problem(good_sensing(), ROSTER) is None
    delivery = RadioDelivery(step=6, packet=[-1, 0] + [-1] * (ROSTER - 2), statuses=[good_status()])
    assert delivery_problem(delivery, ROSTER) is None


def test_forgeries_are_named() -> None:
    bad = good_status()
    bad.robot_id = 99
    assert "roster" in status_problem(bad, ROSTER)
    bad = good_status()
    bad.pose.x = math.nan
    assert "finite" in status_problem(bad, ROSTER)
    bad = good_status()
    bad.known_work = [1, 2]
    assert "lengths" in status_problem(bad, ROSTER)
    bad = good_status()
    bad.known_heard_step = [5, 9]
    assert "future" in status_problem(bad, ROSTER)
    assert "expected" in assignment_problem(RobotStatus(step=6, robot_id=1), ROSTER, 7)
    assert "before" in report_problem(Report.Request(step=3, robot_id=1), ROSTER, 7)
    assert "length" in sensing_problem(good_sensing(ROSTER - 1), ROSTER)
    nan = good_sensing()
    nan.theta[4] = math.inf
    assert "finite" in sensing_problem(nan, ROSTER)
    assert "length" in delivery_problem(RadioDelivery(packet=[-1] * 3), ROSTER)
    assert "outside" in delivery_problem(RadioDelivery(packet=[1] + [-1] * (ROSTER - 1), statuses=[good_status()]),
                                         ROSTER)
    twice = RadioDelivery(packet=[0, 1] + [-1] * (ROSTER - 2), statuses=[good_status(), good_status()])
    assert "twice" in delivery_problem(twice, ROSTER)
    forged = good_status()
    forged.known_ids = [3, 40]
    assert "roster" in delivery_problem(RadioDelivery(packet=[0] * ROSTER, statuses=[forged]), ROSTER)


@settings(max_examples=300, deadline=None)
@given(robot=st.integers(0, 65535), step=st.integers(0, 2**32 - 1), task=st.integers(-128, 127),
       state=st.integers(0, 255), x=st.floats(allow_nan=True, allow_infinity=True),
       ids=st.lists(st.integers(0, 65535), max_size=12), extra=st.integers(0, 3))
def test_random_statuses_never_crash_the_check(robot, step, task, state, x, ids, extra) -> None:
    msg = RobotStatus(step=step, robot_id=robot, task=task, state=state)
    msg.pose.x = x
    msg.known_ids = ids
    msg.known_tasks = [0] * len(ids)
    msg.known_states = [0] * len(ids)
    msg.known_work = [0] * (3 * len(ids) + extra)
    msg.known_heard_step = [0] * len(ids)
    problem = status_problem(msg, ROSTER)
    valid = (robot < ROSTER and -1 <= task < 3 and state < 5 and math.isfinite(x) and extra == 0
             and (not ids or (max(ids) < ROSTER and len(set(ids)) == len(ids))))
    assert (problem is None) == valid, problem


def test_snapshots_of_unequal_arrays_are_named() -> None:
    from aita_msgs.msg import WorldSnapshot

    good = WorldSnapshot(step=5, robot_x=[0.0] * 3, robot_y=[0.0] * 3, robot_theta=[0.0] * 3, robot_task=[0, 1, -1],
                         robot_state=[4, 4, 0], robot_carrying=[False] * 3, robot_active=[True] * 3,
                         robot_distance=[0.0] * 3, robot_activity_changes=[0] * 3,
                         robot_task_changes=[0] * 3, resource_x=[1.0, 2.0],
                         resource_y=[1.0, 2.0], resource_stage=[0, 3])
    assert snapshot_problem(good, 3) is None
    fuzzed = WorldSnapshot(step=5, robot_x=[0.0] * 3, robot_task=[0])
    assert "different lengths" in snapshot_problem(fuzzed)
    assert "roster" in snapshot_problem(good, 4)
