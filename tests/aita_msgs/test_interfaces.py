"""The aita_msgs interfaces import, keep their constants, and round-trip through CDR."""
from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from aita_msgs.msg import (
    Assignment,
    DemandSupply,
    RadioPacket,
    RadioStats,
    RobotSensing,
    RobotStatus,
    WorldSnapshot,
)
from aita_msgs.srv import Report


def _status() -> RobotStatus:
    status = RobotStatus(step=42, robot_id=3, task=Assignment.CLEANING, state=Assignment.CORE_WORKER, carrying=True)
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
    assert RobotSensing.AREA_DUMP != RobotSensing.AREA_TRANSIT != RobotSensing.AREA_WASTE
    assert WorldSnapshot.STAGE_PROCESSED == 3


def test_robot_status_round_trips() -> None:
    status = _status()
    back = deserialize_message(serialize_message(status), RobotStatus)
    assert back == status
    assert back.pose.theta == pytest.approx(0.25)
    assert list(back.known_work) == [1, 2, 3, 4, 5, 6]


def test_radio_packet_nests_a_status() -> None:
    packet = RadioPacket(step=42, receiver_id=9, delivered=True, status=_status())
    back = deserialize_message(serialize_message(packet), RadioPacket)
    assert back.status.robot_id == 3 and back.receiver_id == 9 and back.delivered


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
    snap.robot_switches = np.zeros(n, np.uint32)
    snap.resource_x = rng.uniform(-5, 5, m).astype(np.float32)
    snap.resource_y = rng.uniform(-3.5, 3.5, m).astype(np.float32)
    snap.resource_stage = rng.integers(0, 4, m).astype(np.uint8)
    back = deserialize_message(serialize_message(snap), WorldSnapshot)
    np.testing.assert_array_equal(back.resource_stage, snap.resource_stage)
    np.testing.assert_array_equal(back.robot_task, snap.robot_task)
    assert back.robot_carrying == snap.robot_carrying


@pytest.mark.parametrize("message", [
    Assignment(step=1, robot_id=2, task=Assignment.FORAGING, state=Assignment.TEMP_WORKER, go_home=True),
    RobotSensing(step=3, robot_id=1, carrying=True, area=RobotSensing.AREA_DUMP, visible_resources=4, active=True),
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
