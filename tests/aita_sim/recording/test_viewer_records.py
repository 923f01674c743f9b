"""The viewers' topics the in-process engine records: the live Scene's messages, with zeros
where CDR pads (so that a bag is the same to the byte when recorded again)."""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import PoseArray
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import PointCloud2
from visualization_msgs.msg import MarkerArray

from aita_sim.recording.cdr import Serializer
from aita_sim.recording.viewer_records import RecordedScene
from aita_sim.ros import viewers
from aita_sim.world.arena import Arena


def fields(msg: object) -> object:
    """A message's fields as plain values, nested messages and lists of them included."""
    if hasattr(msg, "get_fields_and_field_types"):
        return {name: fields(getattr(msg, name)) for name in msg.get_fields_and_field_types()}
    if isinstance(msg, list):
        return [fields(item) for item in msg]
    return np.asarray(msg).tolist()


def test_recorded_viewers_read_back_as_the_live_scenes_messages(experiment) -> None:
    from aita_sim.engine.inproc import Simulation

    exp = experiment("run.robots=12", "run.allocator=daita")
    sim = Simulation(exp)
    arena = Arena.from_params(exp.world.arena)
    cdr = Serializer()
    ours = RecordedScene(cdr.store, exp.world.robot.radius, arena)
    live = viewers.Scene(exp.world.robot.radius, arena)
    for _ in range(2):
        for _ in range(150):  # robots moved, work; resources moved on
            sim.step()
        sim.world.state.failed[3] = True  # one robot out of the arena: not drawn
        snapshot, _ = cdr.snapshot(sim.world.state, 0.1)
        written = ours.serialized(snapshot, 0.1)
        expected = viewers.from_snapshot(snapshot, 0.1, live)
        for data, msg, kind in zip(written, expected, (PoseArray, MarkerArray, PointCloud2)):
            # Both as read back: the live messages hold colours as Python floats until serialised.
            assert fields(deserialize_message(data, kind)) == fields(deserialize_message(serialize_message(msg), kind))
        markers = deserialize_message(written[1], MarkerArray)
        robots = markers.markers[0]
        assert len(robots.points) == 11 and robots.header.stamp.sec == sim.world.state.step // 10


def test_the_same_snapshot_gives_the_same_bytes(experiment) -> None:
    from aita_sim.engine.inproc import Simulation

    exp = experiment("run.robots=12", "run.allocator=daita")
    sim = Simulation(exp)
    for _ in range(100):
        sim.step()
    cdr = Serializer()
    snapshot, _ = cdr.snapshot(sim.world.state, 0.1)
    first = RecordedScene(cdr.store, exp.world.robot.radius, Arena.from_params(exp.world.arena))
    second = RecordedScene(cdr.store, exp.world.robot.radius, Arena.from_params(exp.world.arena))
    assert first.serialized(snapshot, 0.1) == second.serialized(snapshot, 0.1)
