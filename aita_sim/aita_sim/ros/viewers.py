"""The viewers' topics (RViz, Foxglove): every robot's pose and a coloured cylinder per robot,
built from the world's state; the world node publishes them at ``ros.viewer_every``."""
from __future__ import annotations

import numpy as np
from geometry_msgs.msg import Pose, PoseArray
from visualization_msgs.msg import Marker, MarkerArray

from aita_allocators.core.vocabulary import is_working
from aita_sim.palette import robot_rgb
from aita_sim.recording import messages
from aita_sim.world.model import WorldState

FRAME = "arena"


def poses_and_markers(s: WorldState, dt: float, robot_radius: float) -> tuple[PoseArray, MarkerArray]:
    """The poses of every robot and one marker per robot, coloured by the task it works on."""
    poses = PoseArray()
    poses.header.frame_id = FRAME
    poses.header.stamp = messages.sim_time(s.step, dt)
    markers = MarkerArray()
    working = is_working(s.state) & (s.task >= 0)
    for i in range(s.pos.shape[0]):
        pose = Pose()
        pose.position.x, pose.position.y = float(s.pos[i, 0]), float(s.pos[i, 1])
        pose.orientation.z, pose.orientation.w = float(np.sin(s.heading[i] / 2)), float(np.cos(s.heading[i] / 2))
        poses.poses.append(pose)
        marker = Marker(id=i, type=Marker.CYLINDER, action=Marker.ADD, ns="robots")
        marker.header = poses.header
        marker.pose = pose
        marker.scale.x = marker.scale.y = 2 * robot_radius
        marker.scale.z = 0.05
        r, g, b = robot_rgb(int(s.task[i]), bool(working[i]))
        marker.color.r, marker.color.g, marker.color.b, marker.color.a = r, g, b, 1.0
        markers.markers.append(marker)
    return poses, markers
