"""The viewers' messages: a pose per robot, one disc per robot in the arena coloured by its
task, the arena's walls and areas, all in the arena frame."""
from __future__ import annotations

import math

import numpy as np
import pytest

from aita_allocators.core.vocabulary import State
from aita_sim.palette import robot_rgb
from aita_sim.ros.viewers import FRAME, Scene
from aita_sim.world.arena import Arena


def test_robots_in_the_arena_are_discs_coloured_by_task_and_every_robot_has_a_pose(experiment) -> None:
    scene = Scene(0.07, Arena.from_params(experiment().world.arena))
    x, y, theta = np.array([1.0, -2.0, 3.0]), np.array([0.5, 0.0, -1.0]), np.array([0.0, math.pi / 2, math.pi])
    task = np.array([0, 2, 1], np.int8)
    state = np.array([State.TEMP_WORKER, State.TEMP_WORKER, State.RESTING], np.int8)
    poses, markers = scene.poses_and_markers(12, 0.1, x, y, theta, task, state, np.array([True, False, True]))
    assert [(p.position.x, p.position.y) for p in poses.poses] == [(1.0, 0.5), (-2.0, 0.0), (3.0, -1.0)]
    assert poses.poses[1].orientation.z == pytest.approx(math.sin(math.pi / 4))
    robots = next(m for m in markers.markers if m.ns == "robots")
    assert [(p.x, p.y) for p in robots.points] == [(1.0, 0.5), (3.0, -1.0)]  # robot 1 is out of the arena
    assert np.allclose([(c.r, c.g, c.b) for c in robots.colors], [robot_rgb(0, True), robot_rgb(1, False)], atol=1e-6)
    assert robots.scale.x == robots.scale.y == pytest.approx(0.14)
    assert {m.ns for m in markers.markers} == {"robots", "arena", "nest areas"}
    assert {m.header.frame_id for m in markers.markers} == {FRAME} and markers.markers[0].header.stamp.nanosec == \
        200_000_000
    # Back in the arena, drawn again; the same message objects, updated.
    _, again = scene.poses_and_markers(13, 0.1, x, y, theta, task, state, np.ones(3, bool))
    assert again is markers and len(robots.points) == len(robots.colors) == 3
