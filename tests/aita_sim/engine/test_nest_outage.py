"""A nest outage in the in-process engine: CAITA robots keep their last assignment while the
nest is down and are served again (by a nest with an empty table) once it is back; DAITA,
which never calls the nest, runs exactly as without the outage."""
from __future__ import annotations

import numpy as np
import pytest

from aita_sim.engine.inproc import Simulation

DOWN, UP = 400, 900


def trace(exp, steps: int) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """Per step: every robot's assigned task and state; and the centre's table size."""
    sim = Simulation(exp)
    tasks, states, known = [], [], []
    for _ in range(steps):
        sim.step()
        tasks.append(sim.world.state.task.copy())
        states.append(sim.world.state.state.copy())
        known.append(int((sim.information_centre.last_report >= 0).sum()) if sim.information_centre is not None else -1)
    return np.array(tasks), np.array(states), known


def test_caita_robots_keep_their_assignment_while_the_nest_is_down(experiment) -> None:
    exp = experiment("run.robots=20", f"faults.nest_down_at={DOWN}", f"faults.nest_up_at={UP}", allocator="caita")
    tasks, states, known = trace(exp, 1400)
    before = np.abs(np.diff(states[100:DOWN].astype(int), axis=0)).sum()
    during = np.abs(np.diff(states[DOWN + 1:UP].astype(int), axis=0)).sum()
    after = np.abs(np.diff(states[UP + 1:].astype(int), axis=0)).sum()
    assert before > 0 and after > 0
    assert during == 0 and (np.diff(tasks[DOWN + 1:UP].astype(int), axis=0) == 0).all()
    # The respawned nest starts from an empty table and learns the robots again.
    assert known[UP - 2] > 0 and known[UP] < known[UP - 2] and known[-1] > known[UP]


def test_an_outage_without_return_freezes_caita_for_good(experiment) -> None:
    exp = experiment("run.robots=20", f"faults.nest_down_at={DOWN}", allocator="caita")
    _, states, _ = trace(exp, 1000)
    assert (np.diff(states[DOWN + 1:].astype(int), axis=0) == 0).all()


@pytest.mark.parametrize("allocator", ["daita", "psi"])
def test_allocators_that_never_call_the_nest_are_unaffected(experiment, allocator: str) -> None:
    plain = experiment("run.robots=12", allocator=allocator)
    outage = experiment("run.robots=12", f"faults.nest_down_at={DOWN}", f"faults.nest_up_at={UP}", allocator=allocator)
    a, b = trace(plain, 1000), trace(outage, 1000)
    assert (a[0] == b[0]).all() and (a[1] == b[1]).all()


def test_outage_steps_are_validated(experiment) -> None:
    from aita_tools.errors import UserError

    with pytest.raises(UserError, match="faults.nest_up_at"):
        experiment("faults.nest_down_at=500", "faults.nest_up_at=400")
    with pytest.raises(UserError, match="faults.nest_up_at"):
        experiment("faults.nest_up_at=400")
    with pytest.raises(UserError, match="ros.report_timeout_s"):
        experiment("ros.report_timeout_s=9", "ros.step_timeout_s=5")
