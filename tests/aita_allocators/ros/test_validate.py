"""Validators never raise, accept what the system itself sends, and reject forgeries."""
from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from aita_allocators.ros import status_rows
from aita_allocators.ros.status_rows import MalformedRows, StatusTable
from aita_allocators.ros.validate import (
    delivery_problem,
    report_problem,
    rows_problem,
    sensing_problem,
    snapshot_problem,
)
from aita_msgs.msg import StatusRows, WorldSensing
from aita_msgs.srv import Report

ROSTER = 10


def good_rows(step: int = 5, robots: tuple[int, ...] = (3,)) -> StatusTable:
    """Robots' rows as a robot process sends them: each remembers robot 3 and robot 4."""
    msg = StatusRows(robot_id=list(robots), live=[True] * len(robots), task=[1] * len(robots),
                     state=[4] * len(robots), go_home=[False] * len(robots), x=[0.0] * len(robots),
                     y=[0.0] * len(robots), theta=[0.0] * len(robots), carrying=[False] * len(robots),
                     work_done=[0] * (3 * len(robots)), demand_belief=[0.0] * (3 * len(robots)),
                     allocator_data=[0.0] * (4 * len(robots)), known_count=[2] * len(robots),
                     known_ids=[3, 4] * len(robots), known_tasks=[1, -1] * len(robots),
                     known_states=[4, 0] * len(robots), known_work=[1, 0, 0, 2, 0, 0] * len(robots),
                     known_heard_step=[step, 2] * len(robots))
    return status_rows.table_of(msg)


def good_sensing(roster: int = ROSTER) -> WorldSensing:
    return WorldSensing(step=5, live=[True] * roster, carrying=[False] * roster, area=[0] * roster,
                        x=[0.0] * roster, y=[0.0] * roster, theta=[0.0] * roster, work_done=[0] * (3 * roster))


def test_what_the_system_sends_is_accepted() -> None:
    assert rows_problem(good_rows(robots=(3, 7)), ROSTER, 5) is None
    assert report_problem(Report.Request(step=7, robot_id=0, task=2, state=3), ROSTER, 7) is None
    assert sensing_problem(good_sensing(), ROSTER) is None
    assert delivery_problem(np.array([-1, 0] + [-1] * (ROSTER - 2)), 1, ROSTER) is None


def test_forgeries_are_named() -> None:
    bad = good_rows()
    bad.robot_id[0] = 99
    assert "roster" in rows_problem(bad, ROSTER, 5)
    assert "twice" in rows_problem(status_rows.concat([good_rows(), good_rows()]), ROSTER, 5)
    bad = good_rows()
    bad.pose[0, 0] = math.nan
    assert "finite" in rows_problem(bad, ROSTER, 5)
    bad = good_rows()
    bad.known_ids[1] = 3
    assert "twice" in rows_problem(bad, ROSTER, 5)
    bad = good_rows()
    bad.known_ids[1] = 40
    assert "roster" in rows_problem(bad, ROSTER, 5)
    assert "future" in rows_problem(good_rows(step=9), ROSTER, 5)
    assert "before" in report_problem(Report.Request(step=3, robot_id=1), ROSTER, 7)
    assert "length" in sensing_problem(good_sensing(ROSTER - 1), ROSTER)
    nan = good_sensing()
    nan.theta[4] = math.inf
    assert "finite" in sensing_problem(nan, ROSTER)
    assert "length" in delivery_problem(np.array([-1] * 3), 1, ROSTER)
    assert "outside" in delivery_problem(np.array([1] + [-1] * (ROSTER - 1)), 1, ROSTER)
    assert "outside" in delivery_problem(np.array([-2] + [-1] * (ROSTER - 1)), 1, ROSTER)


@settings(max_examples=300, deadline=None)
@given(robot=st.integers(0, 65535), step=st.integers(0, 2**32 - 1), task=st.integers(-128, 127),
       state=st.integers(0, 255), x=st.floats(allow_nan=True, allow_infinity=True),
       ids=st.lists(st.integers(0, 65535), max_size=12), extra=st.integers(0, 3))
def test_random_rows_never_crash_the_check(robot, step, task, state, x, ids, extra) -> None:
    msg = StatusRows(robot_id=[robot], live=[True], task=[task], state=[state], go_home=[False], x=[x], y=[0.0],
                     theta=[0.0], carrying=[False], work_done=[0, 0, 0], demand_belief=[0.0] * 3,
                     allocator_data=[0.0] * 4, known_count=[len(ids)], known_ids=ids, known_tasks=[0] * len(ids),
                     known_states=[0] * len(ids), known_work=[0] * (3 * len(ids) + extra),
                     known_heard_step=[0] * len(ids))
    try:
        problem = rows_problem(status_rows.table_of(msg), ROSTER, step)
    except MalformedRows as error:
        problem = str(error)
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
