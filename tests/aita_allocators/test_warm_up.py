"""The warm-up compiles what a robot node's steps call: after it, a robot stepped through a
varied run (broadcasts heard from a neighbour, nest replies, carrying, the dump) compiles no
new kernel. Each allocator runs in a fresh interpreter, so no earlier test's compiling hides
a kernel the warm-up missed."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from aita_allocators.algorithms import available

HELPER = str(Path(__file__).parents[1] / "compiled_kernels.py")
_SCRIPT = r"""
import sys
import numpy as np
from runpy import run_path
kernels = run_path(sys.argv[2])  # tests/compiled_kernels.py
signatures, new_since = kernels["signatures"], kernels["new_since"]
from aita_allocators import warm_up
from aita_allocators.algorithms import create, make_params
from aita_allocators.core.demand import DemandParams
from aita_allocators.core.interface import Context, Inbox, NestReply, Observation
from aita_allocators.core.random import CounterRandom
from aita_tools import config_files
from aita_tools.paths import CONFIG_DIR

name = sys.argv[1]
config = config_files.load(CONFIG_DIR / "default.yaml")
params = make_params(name, config["allocators"][name], config["aita"])
context = Context(roster=6, demand=DemandParams((10.0, 5.0, 2.0), 0.01, 50), gone_after=20, rng=CounterRandom(4))

warm_up.allocator(name, params, context)
before = signatures()
robots = [create(name, params, context) for _ in range(2)]
states = [a.initial_state(np.array([i], np.int64)) for i, a in enumerate(robots)]
heard = [None, None]
for step in range(120):
    for i, a in enumerate(robots):
        other = heard[1 - i]
        inbox = Inbox(packet=np.zeros(1, np.int64), packets=other) if other is not None and step % 3 else \
            Inbox.nothing(1, 6, a.data_width)
        reply = NestReply.nothing(1)
        if step % 7 == 0:
            reply.delivered[0], reply.task[0], reply.state[0] = True, step % 3, 1
            reply.potential[0] = [step % 4, 0, 1]
        obs = Observation(step=step, robot_ids=np.array([i], np.int64), carrying=np.array([step % 5 < 2]),
                          in_dump=np.array([step % 11 == 0]), work_done=np.full((1, 3), step // 4, np.uint32),
                          inbox=inbox, reply=reply, active=np.ones(1, bool))
        states[i], _ = a.step(states[i], obs)
        heard[i] = a.packets(states[i]).copy() if a.broadcasts else None
print(new_since(before))
"""


@pytest.mark.parametrize("name", sorted(available()))
def test_after_the_warm_up_a_robots_steps_compile_nothing(name: str) -> None:
    done = subprocess.run([sys.executable, "-c", _SCRIPT, name, HELPER], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == "none", f"compiled after the warm-up: {done.stdout.strip()}"
