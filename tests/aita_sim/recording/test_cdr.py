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
        msg = deserialize_message(bytes(data), RobotStatus)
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


def test_the_batched_messages_are_what_rosbags_serialises_one_by_one(status_batch) -> None:
    """Written many at once from arrays, each message is the bytes of rosbags' own
    ``serialize_cdr`` of a message made for it."""
    from aita_sim.recording.cdr import _store

    store, cdr = _store(), Serializer()
    types = store.types
    seal = np.zeros(32, np.uint8)

    def stamp(step: int) -> object:
        sec, nanosec = divmod(messages.stamp_ns(step, 0.1), 10**9)
        return types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)

    steps = list(range(0, 70_000, 7))  # 10,000 clocks
    for step, data in zip(steps, cdr.clocks(steps, 0.1)):
        clock = types["rosgraph_msgs/msg/Clock"](clock=stamp(step))
        assert data == store.serialize_cdr(clock, "rosgraph_msgs/msg/Clock")
    rng = np.random.default_rng(3)
    rows = [(s, rng.random(3) * 100, rng.integers(0, 40, 3), int(rng.integers(0, 2000))) for s in steps[:500]]
    written = cdr.demand_supplies(np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
                                  np.array([r[2] for r in rows]), np.array([r[3] for r in rows]), 0.1)
    for (step, demand, supply, processed), data in zip(rows, written):
        msg = types["aita_msgs/msg/DemandSupply"](step, seal, stamp(step), demand, supply.astype(np.uint16), processed)
        assert data == store.serialize_cdr(msg, "aita_msgs/msg/DemandSupply")
    counts = [(s, RadioCounts(*(int(v) for v in rng.integers(0, 2**31, 5)))) for s in steps[:500]]
    written = cdr.radio_stats_of(np.array([s for s, _ in counts]), np.array(
        [[c.sent, c.lost, c.out_of_range, c.dropped_capacity, c.delivered] for _, c in counts]))
    for (step, c), data in zip(counts, written):
        msg = types["aita_msgs/msg/RadioStats"](step, seal, c.sent, c.lost, c.out_of_range, c.dropped_capacity,
                                                c.delivered)
        assert data == store.serialize_cdr(msg, "aita_msgs/msg/RadioStats")
    _, _, _, rows = status_batch(5, 120, 2, roster=400)  # ~2 KiB a status
    written = cdr.statuses(rows, 91)
    assert len(written) == 120
    for row, (robot, data) in enumerate(written):
        lo, hi = rows.offsets[row], rows.offsets[row + 1]
        x, y, theta = rows.pose[row].tolist()
        msg = types["aita_msgs/msg/RobotStatus"](
            step=91, robot_id=robot, live=bool(rows.live[row]), task=int(rows.task[row]), state=int(rows.state[row]),
            go_home=bool(rows.go_home[row]), pose=types["geometry_msgs/msg/Pose2D"](x=x, y=y, theta=theta),
            carrying=bool(rows.carrying[row]), work_done=rows.work_done[row].astype(np.uint32),
            demand_belief=rows.demand_belief[row].astype(np.float64),
            allocator_data=rows.allocator_data[row].astype(np.float64),
            known_ids=rows.known_ids[lo:hi].astype(np.uint16),
            known_tasks=rows.known_tasks[lo:hi].astype(np.int8), known_states=rows.known_states[lo:hi].astype(np.uint8),
            known_work=rows.known_work[lo:hi].astype(np.uint32).reshape(-1),
            known_heard_step=rows.known_heard_step[lo:hi].astype(np.uint32))
        assert data == store.serialize_cdr(msg, "aita_msgs/msg/RobotStatus")
