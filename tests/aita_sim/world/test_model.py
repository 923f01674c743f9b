"""The world: geometry and kinematics, behaviours, pick-up and drop, demand bookkeeping,
workforce changes and faults."""
from __future__ import annotations

import numpy as np
import pytest

from aita_allocators.core.demand import demand_from_work
from aita_allocators.core.random import CounterRandom
from aita_allocators.core.vocabulary import NO_TASK, State
from aita_sim.world.arena import DUMP, TRANSIT, WASTE
from aita_sim.world.model import DUMPED, IN_TRANSIT, PROCESSED, RAW, World
from aita_sim.world.spatial import close_pairs


def make_world(experiment, *overrides, robots=40, seed=0) -> World:
    exp = experiment(f"run.robots={robots}", *overrides)
    return World(exp.world, robots, CounterRandom(seed))


def drive(world: World, steps: int, task) -> None:
    n = world.robots
    tasks = np.broadcast_to(np.asarray(task, np.int8), (n,)).copy()
    states = np.where(tasks >= 0, State.CORE_WORKER, State.RESTING).astype(np.int8)
    for _ in range(steps):
        world.step(tasks, states, np.zeros(n, bool))


def min_gap(world: World) -> float:
    pos = world.state.pos[world.state.active]
    _, _, d = close_pairs(pos, 1.0)
    return float(d.min()) if d.size else np.inf


def test_robots_never_overlap_or_leave_the_arena(experiment) -> None:
    world = make_world(experiment, robots=60)
    r = world.params.robot.radius
    for task in (0, 1, NO_TASK):  # foraging spreads out, nest processing and idling crowd the nest
        for _ in range(10):
            drive(world, 30, task)
            assert min_gap(world) >= 2 * r * 0.98
            pos = world.state.pos
            assert (np.abs(pos[:, 0]) <= world.arena.half_width - r + 1e-9).all()
            assert (np.abs(pos[:, 1]) <= world.arena.half_height - r + 1e-9).all()


def test_speed_never_exceeds_the_thymio_top_speed(experiment) -> None:
    world = make_world(experiment)
    p = world.params
    before = world.state.pos.copy()
    drive(world, 1, 0)
    step = np.sqrt(((world.state.pos - before) ** 2).sum(1))
    # Contacts may push a robot a little; driving alone never exceeds max_speed * dt.
    assert np.median(step) <= p.robot.max_speed * p.dt + 1e-9


def test_avoidance_keeps_robots_further_apart(experiment) -> None:
    def closest_contacts(avoid: bool) -> int:
        world = make_world(experiment, f"robot.avoidance={str(avoid).lower()}", robots=60, seed=3)
        touching = 0
        for _ in range(300):
            drive(world, 1, NO_TASK)  # everyone heads home: a crowd
            _, _, d = close_pairs(world.state.pos, 2 * world.params.robot.radius * 1.05)
            touching += d.size
        return touching

    assert closest_contacts(True) < closest_contacts(False)


def test_idle_robots_go_home_and_stay(experiment) -> None:
    world = make_world(experiment, robots=10)
    drive(world, 900, NO_TASK)
    areas = world.arena.area_of(world.state.pos)
    assert (areas == DUMP).mean() >= 0.9


def test_foragers_bring_resources_home_and_the_demand_follows_the_work(experiment) -> None:
    world = make_world(experiment, robots=20)
    drive(world, 2500, 0)
    s = world.state
    work = world.total_work()
    dumped = np.count_nonzero(s.res_stage == DUMPED)
    assert work[0] >= 5 and dumped == work[0]  # every drop is one dumped resource
    dumped_pos = s.res_pos[s.res_stage == DUMPED]
    assert (world.arena.area_of(dumped_pos) == DUMP).all()
    demand = demand_from_work(experiment().demand, s.step, work)
    assert demand[1] == work[0] and demand[0] == 50 + 5 * (s.step // 500) - work[0]


def test_the_whole_chain_processes_resources(experiment) -> None:
    world = make_world(experiment, robots=30)
    n = world.robots
    tasks = np.array([0] * 10 + [1] * 10 + [2] * 10, np.int8)
    for _ in range(4000):
        world.step(tasks, np.full(n, State.CORE_WORKER, np.int8), np.zeros(n, bool))
    s = world.state
    assert world.processed() > 0
    assert (world.arena.area_of(s.res_pos[s.res_stage == PROCESSED]) == WASTE).all()
    assert (world.arena.area_of(s.res_pos[(s.res_stage == IN_TRANSIT) & (s.res_carrier < 0)]) == TRANSIT).all()
    # Conservation: every resource is in exactly one stage, carried ones by exactly one robot.
    assert s.res_stage.size == 2000
    held = s.carrying[s.carrying >= 0]
    assert len(set(held.tolist())) == held.size
    assert (s.res_carrier[held] == np.flatnonzero(s.carrying >= 0)).all()
    # Work counters are the stage transitions.
    assert world.total_work()[2] == world.processed()


def test_robots_see_only_resources_of_their_task(experiment) -> None:
    world = make_world(experiment, robots=20)
    drive(world, 1500, 2)  # cleaners: nothing is in transit yet, so nothing to pick
    assert (world.state.carrying < 0).all()
    assert (world.state.res_stage == RAW).all()


def test_carriers_keep_their_task_until_they_drop(experiment) -> None:
    world = make_world(experiment, robots=20)
    drive(world, 400, 0)
    carriers = world.state.carrying >= 0
    assert carriers.any()
    n = world.robots
    world.step(np.full(n, 2, np.int8), np.full(n, State.CORE_WORKER, np.int8), np.zeros(n, bool))
    assert (world.state.activity[carriers & (world.state.carrying >= 0)] == 0).all()


def test_distance_activity_changes_and_task_switches_are_counted(experiment) -> None:
    world = make_world(experiment, robots=10)
    idle_carriers = world.state.carrying >= 0
    drive(world, 100, 0)
    drive(world, 100, NO_TASK)
    assert (world.state.distance > 0).all()
    assert (world.state.activity_changes >= 1).all()
    # Resting keeps the label: foraging, idle, foraging again is no task switch ...
    drive(world, 100, 0)
    assert (world.state.task_changes == 0).all() and not idle_carriers.any()
    # ... while a new task is one (once it has dropped what it carried).
    drive(world, 400, 2)
    assert (world.state.task_changes[world.state.activity == 2] == 1).all()
    assert (world.state.label == world.state.activity).all()


def test_nest_processors_leave_after_dropping_and_come_back(experiment) -> None:
    world = make_world(experiment, "workforce.remove_at=300", "workforce.return_at=600",
                       "workforce.remove_task=nest_processing", robots=20)
    n = world.robots
    tasks = np.array([0] * 10 + [1] * 10, np.int8)
    states = np.full(n, State.CORE_WORKER, np.int8)
    for _ in range(300):
        world.step(tasks, states, np.zeros(n, bool))
    carrying_at_removal = world.state.carrying[10:] >= 0
    world.step(tasks, states, np.zeros(n, bool))
    assert world.state.active[:10].all()
    assert not world.state.active[10:][~carrying_at_removal].any()
    for _ in range(299):
        world.step(tasks, states, np.zeros(n, bool))
    assert not world.state.active[10:].any()  # carriers left too, once they had dropped
    assert (world.state.carrying[10:] < 0).all()
    world.step(tasks, states, np.zeros(n, bool))
    assert world.state.active.all()
    assert (world.arena.area_of(world.state.pos[10:]) == DUMP).mean() > 0.5


def test_failed_robots_stand_still(experiment) -> None:
    world = make_world(experiment, "faults.fail_at=10", "faults.fail_robots=[0, 1]", robots=10)
    drive(world, 11, 0)
    still = world.state.pos[:2].copy()
    drive(world, 50, 0)
    np.testing.assert_allclose(world.state.pos[:2], still, atol=0.05)  # pushed at most, never driving
    assert world.supply()[0] == 8


@pytest.mark.parametrize("seed", [0, 7])
def test_same_seed_same_world(experiment, seed) -> None:
    a, b = make_world(experiment, seed=seed), make_world(experiment, seed=seed)
    drive(a, 300, 0)
    drive(b, 300, 0)
    np.testing.assert_array_equal(a.state.pos, b.state.pos)
    np.testing.assert_array_equal(a.state.res_stage, b.state.res_stage)


def test_foragers_with_a_memory_search_near_their_last_find(experiment) -> None:
    """robot.forage_memory_steps: after picking up a raw resource a forager's next search
    waypoints lie around that point; without the memory they spread over the arena."""
    def waypoints(memory_steps: int) -> np.ndarray:
        world = make_world(experiment, f"robot.forage_memory_steps={memory_steps}", "robot.forage_memory_radius=0.5",
                           robots=20)
        s = world.state
        s.forage_point[:] = (1.0, 1.0)
        s.forage_step[:] = 0
        s.res_stage[:] = PROCESSED  # nothing to pick: the robots only search
        world.relist_resources()
        drawn = []
        for _ in range(200):
            s.waypoint[:] = s.pos  # reached: every searcher draws a new waypoint this step
            drive(world, 1, 0)
            drawn.append(s.waypoint.copy())
            s.forage_step[:] = s.step  # keep the memory fresh
        return np.concatenate(drawn)

    near = waypoints(1000)
    assert (np.abs(near - 1.0) <= 0.5 + 1e-9).all()
    anywhere = waypoints(0)
    assert np.abs(anywhere - 1.0).max() > 2.0
