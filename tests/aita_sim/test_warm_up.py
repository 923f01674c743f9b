"""The radio's and the nest's warm-ups compile what their steps call: after them, a varied
stream of broadcasts and reports compiles no new kernel (in a fresh interpreter, so no
earlier test's compiling hides a kernel the warm-up missed)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

HELPER = str(Path(__file__).parents[1] / "compiled_kernels.py")
_SCRIPT = r"""
import sys
import numpy as np
from runpy import run_path
kernels = run_path(sys.argv[2])  # tests/compiled_kernels.py
signatures, new_since = kernels["signatures"], kernels["new_since"]
from aita_allocators.algorithms import create_information_centre, uses_nest
from aita_allocators.algorithms.information_centre import Reports
from aita_allocators.core.interface import Context
from aita_allocators.core.random import CounterRandom
from aita_sim import warm_up
from aita_sim.nest import exchange
from aita_sim.radio import Medium
from aita_tools.config_files import load_experiment

exp = load_experiment("default.yaml", [f"run.allocator={sys.argv[1]}", "run.robots=8", *sys.argv[3:]])

warm_up.radio(exp)
warm_up.nest(exp)
before = signatures()
rng = np.random.default_rng(1)
medium = Medium(exp.radio, CounterRandom(exp.run.seed))
context = Context(roster=8, demand=exp.demand, gone_after=exp.run.gone_after, rng=CounterRandom(exp.run.seed))
centre = create_information_centre(exp.run.allocator, exp.allocator_params, context) if uses_nest(sys.argv[1]) else None
for step in range(80):
    senders = np.flatnonzero(rng.random(8) < 0.7)
    medium.broadcast(step, senders, rng.random((8, 2)) * 10, rng.random(8) < 0.9)
    if centre is not None:
        ids = np.flatnonzero(rng.random(8) < 0.5)
        r = ids.shape[0]
        exchange(centre, medium, Reports(step=step, robot_ids=ids, task=rng.integers(-1, 3, r).astype(np.int8),
                                         state=rng.integers(0, 2, r).astype(np.int8),
                                         potential=rng.integers(0, 4, (r, 3)).astype(np.int16),
                                         work=rng.integers(0, 9, (r, 3)).astype(np.uint32),
                                         carrying=rng.random(r) < 0.5))
print(new_since(before))
"""


@pytest.mark.parametrize("allocator, overrides", [("caita", ()), ("nest_auction", ()), ("daita", ()),
                                                 ("daita", ("radio.draws=receivers",))])
def test_after_the_warm_up_the_radio_and_the_nest_compile_nothing(allocator: str, overrides: tuple[str, ...]) -> None:
    done = subprocess.run([sys.executable, "-c", _SCRIPT, allocator, HELPER, *overrides], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == "none", f"compiled after the warm-up: {done.stdout.strip()}"
