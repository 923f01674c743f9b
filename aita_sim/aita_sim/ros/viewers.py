"""The viewers' topics (RViz, Foxglove): every robot's pose, and markers for the arena (its
walls and nest areas), the robots (a cylinder each, coloured by the task it works on) and the
resources (one point cloud coloured by stage). The world node publishes them live at
``ros.viewer_every``; the recorders write them into the bag beside every snapshot, built from
the snapshot, so a replay in Foxglove or RViz shows the arena."""
from __future__ import annotations

from typing import Any

import numpy as np
from geometry_msgs.msg import Point, Pose, PoseArray
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from aita_allocators.core.vocabulary import is_working
from aita_sim.palette import AREA_COLOURS, STAGE_COLOURS, rgb, robot_rgb
from aita_sim.recording import messages
from aita_sim.world.arena import Arena

FRAME = "arena"
_AREA_CODES = {"dump": 1, "transit": 2, "waste": 3}


def _pose(x: float, y: float, theta: float) -> Pose:
    pose = Pose()
    pose.position.x, pose.position.y = float(x), float(y)
    pose.orientation.z, pose.orientation.w = float(np.sin(theta / 2)), float(np.cos(theta / 2))
    return pose


def _colour(colour: str, alpha: float = 1.0) -> ColorRGBA:
    r, g, b = rgb(colour)
    return ColorRGBA(r=r, g=g, b=b, a=alpha)


def poses_and_markers(step: int, dt: float, robot_radius: float, x: np.ndarray, y: np.ndarray, theta: np.ndarray,
                      task: np.ndarray, state: np.ndarray, active: np.ndarray, arena: Arena | None = None,
                      resources: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
                      cloud: ResourceCloud | None = None) -> tuple[PoseArray, MarkerArray]:
    """Robot poses and markers at ``step``: robots always; the arena and the resources
    (x, y, stage) when given (through ``cloud``, which keeps them between calls, if given)."""
    poses = PoseArray()
    poses.header.frame_id = FRAME
    poses.header.stamp = messages.sim_time(step, dt)
    markers = MarkerArray()
    working = is_working(np.asarray(state)) & (np.asarray(task) >= 0)
    for i in range(len(x)):
        pose = _pose(x[i], y[i], theta[i])
        poses.poses.append(pose)
        marker = Marker(id=i, type=Marker.CYLINDER, action=Marker.ADD if active[i] else Marker.DELETE, ns="robots")
        marker.header = poses.header
        marker.pose = pose
        marker.scale.x = marker.scale.y = 2 * robot_radius
        marker.scale.z = 0.05
        r, g, b = robot_rgb(int(task[i]), bool(working[i]))
        marker.color = ColorRGBA(r=r, g=g, b=b, a=1.0)
        markers.markers.append(marker)
    if arena is not None:
        markers.markers.extend(_arena_markers(arena, poses.header))
    if resources is not None:
        markers.markers.append((cloud or ResourceCloud()).marker(*resources, header=poses.header))
    return poses, markers


def _arena_markers(arena: Arena, header: Any) -> list[Marker]:
    walls = Marker(id=0, type=Marker.LINE_STRIP, action=Marker.ADD, ns="arena", header=header)
    w, h = arena.half_width, arena.half_height
    walls.points = [Point(x=float(px), y=float(py)) for px, py in ((-w, -h), (w, -h), (w, h), (-w, h), (-w, -h))]
    walls.scale.x = 0.03
    walls.color = ColorRGBA(r=0.0, g=0.0, b=0.0, a=1.0)
    walls.pose.orientation.w = 1.0
    out = [walls]
    for name, code in _AREA_CODES.items():
        x0, y0, x1, y1 = (float(v) for v in arena.areas[code])
        area = Marker(id=code, type=Marker.CUBE, action=Marker.ADD, ns="nest areas", header=header)
        area.pose.position.x, area.pose.position.y, area.pose.position.z = (x0 + x1) / 2, (y0 + y1) / 2, -0.01
        area.pose.orientation.w = 1.0
        area.scale.x, area.scale.y, area.scale.z = x1 - x0, y1 - y0, 0.01
        area.color = _colour(AREA_COLOURS[name], 0.6)
        out.append(area)
    return out


class ResourceCloud:
    """The resources' point cloud, kept from one snapshot to the next: only the resources
    that moved or changed stage since the last call get new points (building all 2,000 Point
    objects cost about 15 ms a snapshot; between two snapshots a few dozen change)."""

    def __init__(self) -> None:
        self.palette = [_colour(c) for c in STAGE_COLOURS]
        self.last: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self.points: list[Point] = []
        self.colors: list[ColorRGBA] = []

    def marker(self, x: np.ndarray, y: np.ndarray, stage: np.ndarray, header: Any) -> Marker:
        """The resources' marker (POINTS, coloured by stage) at these positions and stages."""
        x, y, stage = np.asarray(x), np.asarray(y), np.asarray(stage)
        if self.last is None or self.last[0].shape != x.shape:
            changed = np.arange(x.shape[0])
            self.points, self.colors = [Point()] * x.shape[0], [self.palette[0]] * x.shape[0]
        else:
            changed = np.flatnonzero((x != self.last[0]) | (y != self.last[1]) | (stage != self.last[2]))
        for i, px, py, s in zip(changed.tolist(), x[changed].tolist(), y[changed].tolist(), stage[changed].tolist()):
            self.points[i] = Point(x=float(px), y=float(py))
            self.colors[i] = self.palette[int(s)]
        self.last = (x.copy(), y.copy(), stage.copy())
        marker = Marker(id=0, type=Marker.POINTS, action=Marker.ADD, ns="resources", header=header)
        marker.pose.orientation.w = 1.0
        marker.scale.x = marker.scale.y = 0.04
        # Copies of the lists: a message already built keeps its own points.
        marker.points, marker.colors = list(self.points), list(self.colors)
        return marker


def from_snapshot(snapshot: Any, dt: float, robot_radius: float, arena: Arena,
                  cloud: ResourceCloud | None = None) -> tuple[PoseArray, MarkerArray]:
    """The viewers' messages of a WorldSnapshot (what the bag shows beside each snapshot)."""
    return poses_and_markers(int(snapshot.step), dt, robot_radius, np.asarray(snapshot.robot_x),
                             np.asarray(snapshot.robot_y), np.asarray(snapshot.robot_theta),
                             np.asarray(snapshot.robot_task), np.asarray(snapshot.robot_state),
                             np.asarray(snapshot.robot_active, bool), arena,
                             (np.asarray(snapshot.resource_x), np.asarray(snapshot.resource_y),
                              np.asarray(snapshot.resource_stage)), cloud)
