"""The viewers' topics (RViz, Foxglove): every robot's pose; markers for the arena (its walls
and nest areas) and the robots (a flat disc each, coloured by the task it works on); and the
resources as one PointCloud2 coloured by stage (packed ``rgb``, as RViz and Foxglove read it,
plus the ``stage`` itself). The world node publishes them live at ``ros.viewer_every`` (the
resources with the snapshots); the recorders write them into the bag beside every snapshot,
built from the snapshot, so a replay in Foxglove or RViz shows the arena. The cloud is one
binary blob built from the arrays: 2,000 resources as marker points cost ~5 ms a snapshot to
build and serialise, as a cloud ~0.1 ms."""
from __future__ import annotations

from typing import Any

import numpy as np
from geometry_msgs.msg import Point, Pose, PoseArray
from sensor_msgs.msg import PointCloud2, PointField
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from aita_allocators.core.vocabulary import is_working
from aita_sim.palette import AREA_COLOURS, STAGE_COLOURS, rgb, robot_rgb
from aita_sim.recording import messages
from aita_sim.world.arena import Arena

FRAME = "arena"
_AREA_CODES = {"dump": 1, "transit": 2, "waste": 3}


def _colour(colour: str, alpha: float = 1.0) -> ColorRGBA:
    r, g, b = rgb(colour)
    return ColorRGBA(r=r, g=g, b=b, a=alpha)


class Scene:
    """The robots' poses and markers and the arena's markers, built once and updated in place
    from then on. The robots are one SPHERE_LIST marker, a flat disc per robot in the arena,
    coloured by its task: a marker per robot cost rclpy ~27 us each to convert, and made the
    markers the costliest message of a snapshot. What :meth:`poses_and_markers` returns is
    valid until its next call: publish or serialise it first."""

    def __init__(self, robot_radius: float, arena: Arena | None = None) -> None:
        self.arena = arena
        self.poses = PoseArray()
        self.poses.header.frame_id = FRAME
        self.robots = Marker(id=0, type=Marker.SPHERE_LIST, action=Marker.ADD, ns="robots")
        self.robots.scale.x = self.robots.scale.y = 2 * robot_radius
        self.robots.scale.z = 0.05
        self.robots.color.a = 1.0
        self.robots.pose.orientation.w = 1.0
        self.markers = MarkerArray()
        self.markers.markers = [self.robots] + (_arena_markers(arena) if arena is not None else [])
        for marker in self.markers.markers:
            marker.header = self.poses.header  # one header object: a new stamp there serves all
        self._points: list[Point] = []
        self._colours: list[ColorRGBA] = []

    def _grow(self, count: int) -> None:
        self.poses.poses = [Pose() for _ in range(count)]
        self._points = [Point() for _ in range(count)]
        self._colours = [ColorRGBA(a=1.0) for _ in range(count)]

    def poses_and_markers(self, step: int, dt: float, x: np.ndarray, y: np.ndarray, theta: np.ndarray,
                          task: np.ndarray, state: np.ndarray, active: np.ndarray) -> tuple[PoseArray, MarkerArray]:
        """Robot poses and markers at ``step`` (robots, and the arena when the scene has one)."""
        if len(self.poses.poses) != len(x):
            self._grow(len(x))
        self.poses.header.stamp = messages.sim_time(step, dt)
        shown = 0
        for i, (px, py, qz, qw, colour, drawn) in enumerate(robot_drawing(x, y, theta, task, state, active)):
            pose = self.poses.poses[i]
            pose.position.x, pose.position.y = px, py
            pose.orientation.z, pose.orientation.w = qz, qw
            if drawn:
                point, marker_colour = self._points[shown], self._colours[shown]
                point.x, point.y = px, py
                marker_colour.r, marker_colour.g, marker_colour.b = colour
                shown += 1
        self.robots.points = self._points[:shown]
        self.robots.colors = self._colours[:shown]
        return self.poses, self.markers


RobotDrawing = tuple[float, float, float, float, tuple[float, float, float], bool]


def robot_drawing(x: np.ndarray, y: np.ndarray, theta: np.ndarray, task: np.ndarray, state: np.ndarray,
                  active: np.ndarray) -> list[RobotDrawing]:
    """Per robot: its position, its heading as a quaternion's z and w, its disc's colour (its
    task's while it works) and whether it is drawn (robots out of the arena are not)."""
    working = is_working(np.asarray(state)) & (np.asarray(task) >= 0)
    half = np.asarray(theta, np.float64) / 2
    return [(px, py, qz, qw, robot_rgb(int(t), bool(w)), a) for px, py, qz, qw, t, w, a in zip(
        np.asarray(x, np.float64).tolist(), np.asarray(y, np.float64).tolist(), np.sin(half).tolist(),
        np.cos(half).tolist(), np.asarray(task).tolist(), working.tolist(), np.asarray(active, bool).tolist())]


# A resource point: x, y, z and the packed colour as float32, then its stage.
_POINT = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("rgb", "<u4"), ("stage", "u1"), ("pad", "u1", 3)])
_FIELDS = [PointField(name="x", offset=0, datatype=PointField.FLOAT32, count=1),
           PointField(name="y", offset=4, datatype=PointField.FLOAT32, count=1),
           PointField(name="z", offset=8, datatype=PointField.FLOAT32, count=1),
           PointField(name="rgb", offset=12, datatype=PointField.FLOAT32, count=1),
           PointField(name="stage", offset=16, datatype=PointField.UINT8, count=1)]


def _packed(colour: str) -> int:
    r, g, b = (int(round(255 * v)) for v in rgb(colour))
    return (r << 16) | (g << 8) | b


_STAGE_RGB = np.array([_packed(c) for c in STAGE_COLOURS], np.uint32)


def resource_points(x: np.ndarray, y: np.ndarray, stage: np.ndarray) -> np.ndarray:
    """The resources as the cloud's points (x, y, z, packed colour of its stage, stage)."""
    stage = np.asarray(stage, np.uint8)
    points = np.zeros(stage.shape[0], _POINT)
    points["x"], points["y"], points["stage"] = x, y, stage
    points["rgb"] = _STAGE_RGB[stage]
    return points


def resource_cloud(step: int, dt: float, x: np.ndarray, y: np.ndarray, stage: np.ndarray) -> PointCloud2:
    """The resources at ``step`` as one point cloud, each point coloured by its stage."""
    points = resource_points(x, y, stage)
    cloud = PointCloud2(height=1, width=points.shape[0], fields=_FIELDS, is_bigendian=False,
                        point_step=_POINT.itemsize, row_step=_POINT.itemsize * points.shape[0], is_dense=True)
    cloud.header.frame_id = FRAME
    cloud.header.stamp = messages.sim_time(step, dt)
    cloud.data = points.tobytes()
    return cloud


def _arena_markers(arena: Arena) -> list[Marker]:
    walls = Marker(id=0, type=Marker.LINE_STRIP, action=Marker.ADD, ns="arena")
    w, h = arena.half_width, arena.half_height
    walls.points = [Point(x=float(px), y=float(py)) for px, py in ((-w, -h), (w, -h), (w, h), (-w, h), (-w, -h))]
    walls.scale.x = 0.03
    walls.color = ColorRGBA(r=0.0, g=0.0, b=0.0, a=1.0)
    walls.pose.orientation.w = 1.0
    out = [walls]
    for name, code in _AREA_CODES.items():
        x0, y0, x1, y1 = (float(v) for v in arena.areas[code])
        area = Marker(id=code, type=Marker.CUBE, action=Marker.ADD, ns="nest areas")
        area.pose.position.x, area.pose.position.y, area.pose.position.z = (x0 + x1) / 2, (y0 + y1) / 2, -0.01
        area.pose.orientation.w = 1.0
        area.scale.x, area.scale.y, area.scale.z = x1 - x0, y1 - y0, 0.01
        area.color = _colour(AREA_COLOURS[name], 0.6)
        out.append(area)
    return out


def from_snapshot(snapshot: Any, dt: float, scene: Scene) -> tuple[PoseArray, MarkerArray, PointCloud2]:
    """The viewers' messages of a WorldSnapshot (what the bag shows beside each snapshot)."""
    step = int(snapshot.step)
    poses, markers = scene.poses_and_markers(step, dt, np.asarray(snapshot.robot_x), np.asarray(snapshot.robot_y),
                                             np.asarray(snapshot.robot_theta), np.asarray(snapshot.robot_task),
                                             np.asarray(snapshot.robot_state), np.asarray(snapshot.robot_active, bool))
    cloud = resource_cloud(step, dt, np.asarray(snapshot.resource_x), np.asarray(snapshot.resource_y),
                           np.asarray(snapshot.resource_stage))
    return poses, markers, cloud
