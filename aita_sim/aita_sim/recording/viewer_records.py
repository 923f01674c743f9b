"""The viewers' topics beside each snapshot in a bag written by the in-process engine: the
messages of :class:`aita_sim.ros.viewers.Scene`, made and serialised by rosbags from the bag's
own type definitions.

rclpy's serializer leaves CDR's padding bytes as it finds them in memory, so that the same
markers came out as different bytes from run to run; rosbags writes the padding as zeros, so
a run's bag is the same to the byte whenever it is recorded again (and rosbags is the faster
here: ~140 us a snapshot against ~180). The scene's fixed markers are taken once from the
live node set's Scene (rclpy's messages read back by rosbags), so both draw the same arena.
"""
from __future__ import annotations

from typing import Any

import numpy as np
from rclpy.serialization import serialize_message

from aita_sim.recording.messages import stamp_ns
from aita_sim.ros import viewers
from aita_sim.world.arena import Arena

POSES, MARKERS, CLOUD = "geometry_msgs/msg/PoseArray", "visualization_msgs/msg/MarkerArray", \
    "sensor_msgs/msg/PointCloud2"


class RecordedScene:
    """The viewers' bytes of snapshots, one scene kept from snapshot to snapshot."""

    def __init__(self, store: Any, robot_radius: float, arena: Arena) -> None:
        self._store = store
        types = store.types
        self._point, self._quaternion = types["geometry_msgs/msg/Point"], types["geometry_msgs/msg/Quaternion"]
        self._pose, self._colour = types["geometry_msgs/msg/Pose"], types["std_msgs/msg/ColorRGBA"]
        self._time = types["builtin_interfaces/msg/Time"]
        template = viewers.Scene(robot_radius, arena)
        nobody = np.zeros(0)
        poses, markers = template.poses_and_markers(0, 1.0, nobody, nobody, nobody, nobody, nobody, nobody)
        self._poses = store.deserialize_cdr(serialize_message(poses), POSES)
        self._markers = store.deserialize_cdr(serialize_message(markers), MARKERS)
        self._robots = self._markers.markers[0]
        self._cloud = store.deserialize_cdr(serialize_message(viewers.resource_cloud(0, 1.0, nobody, nobody, nobody)),
                                            CLOUD)

    def serialized(self, snapshot: Any, dt: float) -> tuple[bytes, bytes, bytes]:
        """The poses, markers and resource cloud beside a WorldSnapshot, as CDR bytes."""
        step = int(snapshot.step)
        sec, nanosec = divmod(stamp_ns(step, dt), 1_000_000_000)
        stamp = self._time(sec=sec, nanosec=nanosec)
        point, quaternion, pose, colour = self._point, self._quaternion, self._pose, self._colour
        drawing = viewers.robot_drawing(snapshot.robot_x, snapshot.robot_y, snapshot.robot_theta,
                                        snapshot.robot_task, snapshot.robot_state, snapshot.robot_active)
        self._poses.header.stamp = stamp
        self._poses.poses = [pose(position=point(x=px, y=py, z=0.0), orientation=quaternion(x=0.0, y=0.0, z=qz, w=qw))
                             for px, py, qz, qw, _, _ in drawing]
        for marker in self._markers.markers:
            marker.header.stamp = stamp
        self._robots.points = [point(x=px, y=py, z=0.0) for px, py, _, _, _, drawn in drawing if drawn]
        self._robots.colors = [colour(r=rgb[0], g=rgb[1], b=rgb[2], a=1.0) for *_, rgb, drawn in drawing if drawn]
        points = viewers.resource_points(snapshot.resource_x, snapshot.resource_y, snapshot.resource_stage)
        self._cloud.header.stamp = stamp
        self._cloud.width, self._cloud.row_step = points.shape[0], points.nbytes
        self._cloud.data = points.view(np.uint8)
        store = self._store
        return (bytes(store.serialize_cdr(self._poses, POSES)), bytes(store.serialize_cdr(self._markers, MARKERS)),
                bytes(store.serialize_cdr(self._cloud, CLOUD)))
