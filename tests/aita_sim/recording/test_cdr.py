"""The bag's per-step messages serialised from arrays read back, by rclpy, as the messages
the live node set publishes."""
from __future__ import annotations

import numpy as np
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock

from aita_msgs.msg import DemandSupply, RadioStats, RobotStatus
from aita_sim.radio import RadioCounts
from aita_sim.recording import messages
from aita_sim.recording.cdr import Serializer


def fields(msg: object) -> dict:
    """A message's fields as plain values, nested messages included."""
    out = {}
    for name in msg.get_fields_and_field_types():  # type: ignore[attr-defined]
        value = getattr(msg, name)
        out[name] = fields(value) if hasattr(value, "get_fields_and_field_types") else np.asarray(value).tolist()
    return out


def test_clock_demand_supply_and_radio_counts_read_back_as_the_node_sets_messages() -> None:
    cdr = Serializer()
    for step in (0, 7, 123_456):
        assert fields(deserialize_message(cdr.clock(step, 0.1), Clock)) == fields(messages.clock(step, 0.1))
        demand, supply = np.array([25.5, -3.0, 1e6]), np.array([4, 0, 65535])
        ours = deserialize_message(cdr.demand_supply(step, 0.1, demand, supply, 99), DemandSupply)
        assert fields(ours) == fields(messages.demand_supply(step, 0.1, demand, supply, 99))
        counts = RadioCounts(sent=40 + step, lost=3, out_of_range=2, dropped_capacity=30, delivered=5)
        ours = deserialize_message(cdr.radio_stats(step, counts), RadioStats)
        assert fields(ours) == fields(messages.radio_stats(step, counts))
    # The same bytes rclpy writes, where Fast CDR leaves no padding uninitialised.
    assert cdr.clock(55, 0.1) == serialize_message(messages.clock(55, 0.1))


def test_a_snapshot_is_the_bytes_the_world_node_publishes(experiment) -> None:
    from aita_sim.engine.inproc import Simulation

    sim = Simulation(experiment("run.robots=12", "run.allocator=daita"))
    for _ in range(300):  # robots moved, carry, changed activity; resources moved on
        sim.step()
    state = sim.world.state
    state.failed[2] = True
    msg, data = Serializer().snapshot(state, 0.1)
    assert data == serialize_message(messages.snapshot(state, 0.1))
    assert msg.step == 300 and len(msg.resource_stage) == state.res_stage.shape[0]
    assert (state.carrying >= 0).any() and (state.activity_changes > 0).any() and (state.res_stage > 0).any()


def test_a_row_is_the_robots_own_status(status_batch) -> None:
    ids, decision, packets, rows = status_batch(3, 5, 1)
    written = Serializer().statuses(rows, 77)
    assert [robot for robot, _ in written] == ids.tolist()
    for i, (_, data) in enumerate(written):
        msg = deserialize_message(data, RobotStatus)
        assert (msg.step, msg.robot_id, msg.task, msg.state) == (77, ids[i], rows.task[i], rows.state[i])
        assert (msg.live, msg.go_home, msg.carrying) == (rows.live[i], rows.go_home[i], rows.carrying[i])
        assert (msg.pose.x, msg.pose.y, msg.pose.theta) == tuple(rows.pose[i])
        assert list(msg.work_done) == rows.work_done[i].tolist()
        assert list(msg.demand_belief) == decision.demand_belief[i].tolist()
        known = np.flatnonzero(packets.heard[i] >= 0)
        np.testing.assert_array_equal(np.asarray(msg.known_ids), known)
        np.testing.assert_array_equal(np.asarray(msg.known_tasks), packets.task[i, known])
        np.testing.assert_array_equal(np.asarray(msg.known_states), packets.state[i, known])
        np.testing.assert_array_equal(np.asarray(msg.known_heard_step), packets.heard[i, known])
        np.testing.assert_array_equal(np.asarray(msg.known_work).reshape(-1, 3), packets.work[i, known])
        assert msg.allocator_data[0] == packets.data[i, 0] and list(msg.allocator_data[1:]) == [0.0] * 3
