"""The thesis program's world mechanisms, each switched on alone: stage holds and waits, the
random-walk search, the return to the last pick-up point, marker drop points, the start at
home. The default model has none of them (tested throughout test_model)."""
from __future__ import annotations

import numpy as np
import pytest

from aita_allocators.core.random import CounterRandom
from aita_allocators.core.vocabulary import NO_TASK, State
from aita_sim.world.arena import DUMP, TRANSIT, WASTE
from aita_sim.world.model import DUMPED, IN_TRANSIT, RAW, World
from aita_sim.world.resources import HOLDING, MOVING, WAITING


def make_world(experiment, *overrides, robots=1, seed=0) -> World:
    exp = experiment(f"run.robots={robots}", "arena.resources=4", *overrides)
    return World(exp.world, robots, CounterRandom(seed))


def centre(world: World, area: int) -> np.ndarray:
    x0, y0, x1, y1 = world.arena.areas[area]
    return np.array([(x0 + x1) / 2, (y0 + y1) / 2])


def step(world: World, task: int, steps: int = 1) -> None:
    n = world.robots
    state = State.CORE_WORKER if task >= 0 else State.RESTING
    for _ in range(steps):
        world.step(np.full(n, task, np.int8), np.full(n, state, np.int8), np.zeros(n, bool))


def put_resource(world: World, where: np.ndarray, stage: int) -> None:
    """Resource 0 at ``where`` in ``stage``; the others far away, processed."""
    s = world.state
    s.res_stage[:] = 3
    s.res_stage[0], s.res_pos[0] = stage, where
    s.pos[0] = where
    world.relist_resources()


def test_a_nest_processor_holds_its_resource_200_steps_where_it_picked_it(experiment) -> None:
    world = make_world(experiment, "stages.pick_hold=[0, 200, 0]")
    put_resource(world, centre(world, DUMP), DUMPED)
    step(world, 1)
    s = world.state
    assert s.carrying[0] == 0 and s.dwell_kind[0] == HOLDING
    picked_at, where = s.step - 1, s.pos[0].copy()
    while s.step < picked_at + 200:
        step(world, 1)
        assert np.allclose(s.pos[0], where) and s.carrying[0] == 0
    step(world, 1, 5)
    assert s.dwell_kind[0] == MOVING and not np.allclose(s.pos[0], where)


def test_a_forager_waits_50_to_150_steps_before_its_drop_counts(experiment) -> None:
    waits = []
    for seed in range(12):
        world = make_world(experiment, "stages.drop_wait=[[50, 150], [0, 0], [0, 0]]", seed=seed)
        s = world.state
        put_resource(world, np.array([3.0, 0.0]), RAW)
        step(world, 0)
        assert s.carrying[0] == 0
        while s.dwell_kind[0] != WAITING and s.step < 2000:
            step(world, 0)
        started, where = s.step - 1, s.pos[0].copy()
        assert world.arena.area_of(where[None])[0] == DUMP and s.work[0, 0] == 0
        while s.carrying[0] >= 0:
            step(world, 0)
            if s.carrying[0] >= 0:
                assert np.allclose(s.pos[0], where)  # it stands still while it waits
        assert s.work[0, 0] == 1 and s.res_stage[0] == DUMPED
        waits.append(s.step - 1 - started)
    assert min(waits) >= 50 and max(waits) <= 150 and len(set(waits)) > 6


def test_a_cleaner_waits_exactly_50_steps_in_the_waste_area(experiment) -> None:
    world = make_world(experiment, "stages.drop_wait=[[0, 0], [0, 0], [50, 50]]")
    s = world.state
    put_resource(world, centre(world, TRANSIT), IN_TRANSIT)
    step(world, 2)
    while s.dwell_kind[0] != WAITING and s.step < 3000:
        step(world, 2)
    started = s.step - 1
    assert world.arena.area_of(s.pos[:1])[0] == WASTE
    while s.carrying[0] >= 0:
        step(world, 2)
    assert s.step - 1 - started == 50 and world.processed() == 4  # three were processed already


def test_a_random_walking_forager_moves_about_a_centimetre_a_step(experiment) -> None:
    world = make_world(experiment, "robot.search=random_walk", "arena.resources=0", robots=10)
    s = world.state
    step(world, 0, 50)  # steering toward the first direction
    before, travelled = s.pos.copy(), s.distance.copy()
    step(world, 0, 500)
    per_step = (s.distance - travelled) / 500
    assert np.all(per_step <= 0.1 * 0.1 + 1e-9) and np.median(per_step) > 0.005
    # It wanders: net displacement well below the path length (a straight driver's would match).
    net = np.sqrt(((s.pos - before) ** 2).sum(1))
    assert np.median(net / (s.distance - travelled)) < 0.9
    straight = make_world(experiment, "arena.resources=0", robots=10)
    step(straight, 0, 550)
    assert np.median(straight.state.distance) > 2 * np.median(s.distance)  # top speed 0.02 m a step


@pytest.mark.parametrize("search", ["random_walk", "waypoints"])
def test_after_its_drop_a_forager_drives_back_to_where_it_picked_up(experiment, search: str) -> None:
    world = make_world(experiment, f"robot.search={search}", "robot.return_to_pickup=true")
    s = world.state
    found = np.array([3.0, 1.0])
    put_resource(world, found, RAW)
    step(world, 0)
    while s.carrying[0] >= 0 and s.step < 3000:
        step(world, 0)
    step(world, 0)
    assert s.returning[0] and np.allclose(s.waypoint[0], found)
    for _ in range(3000):
        step(world, 0)
        if not s.returning[0]:
            break
    assert np.linalg.norm(s.pos[0] - found) < 0.15  # back there (then it random-walks again)


def test_marker_drop_points_are_the_areas_centres_and_a_drop_counts_on_entering(experiment) -> None:
    world = make_world(experiment, "robot.drop_point=marker")
    s = world.state
    put_resource(world, centre(world, DUMP), DUMPED)
    step(world, 1)
    assert np.allclose(s.waypoint[0], centre(world, TRANSIT))
    while s.carrying[0] >= 0 and s.step < 2000:
        step(world, 1)
    # Dropped inside the transit area, short of its centre (the marker is where it steers).
    assert s.res_stage[0] == IN_TRANSIT and world.arena.area_of(s.pos[:1])[0] == TRANSIT
    assert np.linalg.norm(s.pos[0] - centre(world, TRANSIT)) > world.params.robot.waypoint_reached


def test_the_swarm_starts_at_home_idle(experiment) -> None:
    world = make_world(experiment, "robot.start=home", robots=40)
    assert (world.arena.area_of(world.state.pos) == DUMP).all()
    assert (world.state.activity == NO_TASK).all()
    # A swarm too large for the dump area starts packed around it, never overlapping.
    big = make_world(experiment, "robot.start=home", robots=100)
    pos = big.state.pos
    d = np.sqrt(((pos[:, None] - pos[None]) ** 2).sum(-1)) + np.eye(100) * 9
    assert d.min() >= 2 * big.params.robot.radius
    assert np.linalg.norm(pos.mean(0) - centre(big, DUMP)) < 0.5
