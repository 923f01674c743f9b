"""The aita_msgs interfaces import, keep their constants, and round-trip through CDR."""
from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from aita_msgs.msg import (
    Assignment,
    DemandSupply,
    RadioDelivery,
    RadioStats,
    RobotStatus,
    StatusRows,
    WorldSensing,
    WorldSnapshot,
)
from aita_msgs.srv import Report


def _status() -> RobotStatus:
    status = RobotStatus(step=42, robot_id=3, live=True, task=Assignment.CLEANING, state=Assignment.CORE_WORKER,
                         go_home=True, carrying=True)
    status.pose.x, status.pose.y, status.pose.theta = 1.5, -2.0, 0.25
    status.work_done = [5, 4, 3]
    status.demand_belief = [50.0, 1.0, 0.5]
    status.allocator_data = [128.0, 0.0, 0.0, 0.0]
    status.known_ids = [0, 1]
    status.known_tasks = [0, -1]
    status.known_states = [4, 0]
    status.known_work = [1, 2, 3, 4, 5, 6]
    status.known_heard_step = [40, 41]
    return status


def test_task_and_state_constants_match_the_vocabulary() -> None:
    assert (Assignment.NO_TASK, Assignment.FORAGING, Assignment.NEST_PROCESSING, Assignment.CLEANING) == (-1, 0, 1, 2)
    states = [Assignment.RESTING, Assignment.FIRST_RESERVE, Assignment.SECOND_RESERVE,
              Assignment.TEMP_WORKER, Assignment.CORE_WORKER]
    assert states == [0, 1, 2, 3, 4]
    assert WorldSensing.AREA_DUMP != WorldSensing.AREA_TRANSIT != WorldSensing.AREA_WASTE
    assert WorldSnapshot.STAGE_PROCESSED == 3


def test_robot_status_round_trips() -> None:
    status = _status()
    back = deserialize_message(serialize_message(status), RobotStatus)
    assert back == status
    assert back.pose.theta == pytest.approx(0.25)
    assert list(back.known_work) == [1, 2, 3, 4, 5, 6]


def test_radio_delivery_carries_each_broadcast_once_as_a_row() -> None:
    rows = StatusRows(robot_id=[3], task=[1], known_count=[2], known_ids=[3, 4], known_work=[1, 2, 3, 4, 5, 6])
    delivery = RadioDelivery(step=42, packet=[0, -1, 0], statuses=rows)
    back = deserialize_message(serialize_message(delivery), RadioDelivery)
    assert list(back.packet) == [0, -1, 0] and back.statuses == rows


def test_the_recorder_finds_step_robot_and_live_at_fixed_offsets() -> None:
    """The recorder reads these three fields from the CDR bytes without deserialising."""
    import struct

    data = serialize_message(_status())
    assert struct.unpack_from("<IH?", data, 4) == (42, 3, True)


def test_world_sensing_has_a_row_per_robot() -> None:
    n = 5
    sensing = WorldSensing(step=9, nest_down=True, live=[True] * n, carrying=[False, True, False, False, False],
                           area=[0, 1, 2, 3, 0], x=[0.5] * n, y=[-1.0] * n, theta=[0.1] * n,
                           work_done=list(range(3 * n)))
    back = deserialize_message(serialize_message(sensing), WorldSensing)
    assert back.carrying[1] and list(back.area) == [0, 1, 2, 3, 0] and list(back.work_done[3:6]) == [3, 4, 5]


def test_world_snapshot_carries_flat_arrays() -> None:
    n, m = 40, 2000
    rng = np.random.default_rng(0)
    snap = WorldSnapshot(step=7)
    snap.robot_x = rng.uniform(-5, 5, n).astype(np.float32)
    snap.robot_y = rng.uniform(-3.5, 3.5, n).astype(np.float32)
    snap.robot_theta = np.zeros(n, np.float32)
    snap.robot_task = rng.integers(-1, 3, n).astype(np.int8)
    snap.robot_state = np.full(n, Assignment.CORE_WORKER, np.uint8)
    snap.robot_carrying = [bool(b) for b in rng.integers(0, 2, n)]
    snap.robot_active = [True] * n
    snap.robot_distance = np.zeros(n, np.float32)
    snap.robot_activity_changes = np.zeros(n, np.uint32)
    snap.robot_task_changes = np.zeros(n, np.uint32)
    snap.resource_x = rng.uniform(-5, 5, m).astype(np.float32)
    snap.resource_y = rng.uniform(-3.5, 3.5, m).astype(np.float32)
    snap.resource_stage = rng.integers(0, 4, m).astype(np.uint8)
    back = deserialize_message(serialize_message(snap), WorldSnapshot)
    np.testing.assert_array_equal(back.resource_stage, snap.resource_stage)
    np.testing.assert_array_equal(back.robot_task, snap.robot_task)
    assert back.robot_carrying == snap.robot_carrying


@pytest.mark.parametrize("message", [
    Assignment(step=1, robot_id=2, task=Assignment.FORAGING, state=Assignment.TEMP_WORKER, go_home=True),
    RadioStats(step=5, sent=39, lost=12, out_of_range=0, dropped_capacity=26, delivered=1),
    DemandSupply(step=5, demand=[50.0, 3.0, 1.0], supply=[20, 3, 1], processed=17),
])
def test_small_messages_round_trip(message: object) -> None:
    assert deserialize_message(serialize_message(message), type(message)) == message


def test_report_service_types_round_trip() -> None:
    request = Report.Request(step=600, robot_id=4, task=Assignment.FORAGING, state=Assignment.TEMP_WORKER)
    request.potentials = [0, 2, 3]
    request.work_done = [10, 0, 0]
    response = Report.Response(delivered=True, task=Assignment.CLEANING, state=Assignment.TEMP_WORKER)
    response.demand = [40.0, 2.0, 1.0]
    assert deserialize_message(serialize_message(request), Report.Request) == request
    assert deserialize_message(serialize_message(response), Report.Response) == response
