"""The free index the world's step keeps: at every step it lists exactly the free resources,
each in the cell where it lies, on well-formed chains."""
from __future__ import annotations

import numpy as np
import pytest

from aita_allocators.core.random import CounterRandom
from aita_allocators.core.vocabulary import State
from aita_sim.world.free_index import NOT_LISTED, FreeIndex
from aita_sim.world.model import PROCESSED, World
from aita_sim.world.resources import RAW
from aita_tools.config_files import load_experiment


def listed_by_cell(index: FreeIndex) -> dict[int, set[int]]:
    """Walk every chain forwards, checking the back links and the cells on the way."""
    out: dict[int, set[int]] = {}
    for c in range(index.head.shape[0]):
        r, before, seen = int(index.head[c]), -1, set()
        while r >= 0:
            assert r not in seen, "a chain loops"
            assert index.prev[r] == before and index.cell[r] == c
            seen.add(r)
            before, r = r, int(index.nxt[r])
        if seen:
            out[c] = seen
    return out


def expected_by_cell(world: World) -> dict[int, set[int]]:
    """The free resources, binned afresh where they lie."""
    s = world.state
    fresh = FreeIndex.build(s.res_pos, s.res_stage, s.res_carrier, PROCESSED, world.params.robot.pickup_radius,
                            world.arena.half_width, world.arena.half_height)
    assert np.array_equal(fresh.grid, s.free.grid)
    return listed_by_cell(fresh)


@pytest.mark.parametrize("profile", ["default.yaml", "thesis_code.yaml"])
def test_the_step_keeps_the_free_index_exact(profile: str) -> None:
    exp = load_experiment(profile, ["run.robots=30", "arena.resources=300"])
    world = World(exp.world, 30, CounterRandom(3))
    rng = np.random.default_rng(0)
    picks = drops = 0
    for step in range(1500):
        task = rng.integers(0, 3, 30).astype(np.int8) if step % 200 == 0 else world.state.task.copy()
        before = world.state.res_carrier.copy()
        world.step(task, np.full(30, State.CORE_WORKER, np.int8), np.zeros(30, bool))
        after = world.state.res_carrier
        picks += int(((before < 0) & (after >= 0)).sum())
        drops += int(((before >= 0) & (after < 0)).sum())
        if step % 25 == 0:
            assert listed_by_cell(world.state.free) == expected_by_cell(world)
    s = world.state
    listed = s.free.cell != NOT_LISTED
    assert np.array_equal(listed, (s.res_carrier < 0) & (s.res_stage < PROCESSED))
    assert picks > 10 and drops > 5, (picks, drops)  # the run did pick and drop


def test_relisting_after_an_edit_by_hand_finds_the_moved_resource() -> None:
    exp = load_experiment("default.yaml", ["run.robots=4"])
    world = World(exp.world, 4, CounterRandom(1))
    s = world.state
    s.res_stage[:] = PROCESSED
    s.res_stage[7], s.res_pos[7] = RAW, s.pos[0]
    world.relist_resources()
    assert listed_by_cell(s.free) == {int(s.free.cell[7]): {7}}
    world.step(np.zeros(4, np.int8), np.full(4, State.CORE_WORKER, np.int8), np.zeros(4, bool))
    assert s.carrying[0] == 7 and s.free.cell[7] == NOT_LISTED
