"""Test-session setup: DDS stays on loopback and this session gets its own ROS domain."""
from __future__ import annotations

from aita_allocators.ros import dds

# Set before any test imports rclpy; subprocesses started by tests inherit it.
# Kept at module level so the domain claim lasts for the whole session.
CONTAINMENT = dds.contain()


import numpy as np  # noqa: E402
import pytest  # noqa: E402

from aita_tools import config_files  # noqa: E402
from aita_tools.paths import CONFIG_DIR  # noqa: E402


@pytest.fixture(scope="session")
def default_config() -> dict:
    """configs/default.yaml as a mapping (tests copy before changing it)."""
    return config_files.load(CONFIG_DIR / "default.yaml")


@pytest.fixture(scope="session")
def aita_params(default_config: dict):
    """AITA parameters with the shipped defaults."""
    from aita_allocators.core.aita import AitaParams
    from aita_allocators.core.typed_config import build

    return build(AitaParams, default_config["aita"], "aita")


def _make_allocator(config: dict, name: str, roster: int, seed: int = 0, gone_after: int = 2000,
                   demand: tuple[float, float, float] = (10.0, 0.0, 0.0), increase: float = 0.0,
                   demand_period: int = 500,
                   **overrides):
    """An allocator from the default config, with section overrides."""
    from aita_allocators.algorithms import create, make_params
    from aita_allocators.core.demand import DemandParams
    from aita_allocators.core.interface import Context
    from aita_allocators.core.random import CounterRandom

    section = {**config["allocators"][name], **overrides}
    params = make_params(name, section, config["aita"])
    context = Context(roster=roster, demand=DemandParams(demand, increase, demand_period), gone_after=gone_after,
                      rng=CounterRandom(seed))
    return create(name, params, context)


def _observation(step: int, ids, carrying=None, in_dump=None, work=None, inbox=None, reply=None):
    """An Observation for robots ``ids`` with sensible empty defaults."""
    from aita_allocators.core.interface import Inbox, NestReply, Observation

    ids = np.asarray(ids, np.int64)
    b = ids.shape[0]
    return Observation(step=step, robot_ids=ids,
                       carrying=np.zeros(b, bool) if carrying is None else np.asarray(carrying, bool),
                       in_dump=np.zeros(b, bool) if in_dump is None else np.asarray(in_dump, bool),
                       work_done=np.zeros((b, 3), np.uint32) if work is None else np.asarray(work, np.uint32),
                       inbox=inbox if inbox is not None else Inbox.nothing(b, 1),
                       reply=reply if reply is not None else NestReply.nothing(b))


@pytest.fixture(scope="session")
def make_allocator(default_config: dict):
    """Factory: ``make_allocator(name, roster, seed=0, demand=(...), **section_overrides)``."""
    return lambda name, roster, **kw: _make_allocator(default_config, name, roster, **kw)


@pytest.fixture(scope="session")
def observe():
    """Factory: ``observe(step, ids, carrying=..., in_dump=..., work=..., inbox=..., reply=...)``."""
    return _observation


@pytest.fixture(scope="session")
def experiment():
    """Factory: an Experiment from configs/default.yaml with ``--set``-style overrides."""
    from aita_tools.config_files import load_experiment

    return lambda *overrides, **kw: load_experiment("default.yaml", list(overrides), **kw)


@pytest.fixture(scope="session", autouse=True)
def no_shared_memory_left_behind():
    """Fast DDS shared-memory files that this session's processes created and nobody holds
    any more (a participant killed or torn down without cleanup) are removed at the end."""
    from aita_tools.shm import clean_shm, shm_files

    before = shm_files()
    yield
    clean_shm(before)


def _status_batch(seed: int, robots: int, width: int, roster: int = 12):
    """A batch's decision and broadcasts with random gossip tables (about half the roster
    known), and its status rows: (ids, decision, packets, rows)."""
    from aita_allocators.core.interface import Decision, Packets
    from aita_allocators.ros import status_rows

    rng = np.random.default_rng(seed)
    ids = rng.choice(roster, robots, replace=False)
    heard = np.where(rng.random((robots, roster)) < 0.5, rng.integers(0, 100, (robots, roster)), -1)
    packets = Packets(sender=ids.astype(np.int64), task=rng.integers(-1, 3, (robots, roster)).astype(np.int8),
                      state=rng.integers(0, 5, (robots, roster)).astype(np.int8),
                      work=rng.integers(0, 1000, (robots, roster, 3)).astype(np.uint32), heard=heard,
                      data=rng.random((robots, width)))
    # Entries never heard carry nothing (the allocators keep them at their defaults).
    packets.task[heard < 0], packets.state[heard < 0], packets.work[heard < 0] = -1, 0, 0
    decision = Decision(task=rng.integers(-1, 3, robots).astype(np.int8),
                        state=rng.integers(0, 5, robots).astype(np.int8), potential=np.zeros((robots, 3), np.int16),
                        go_home=rng.random(robots) < 0.5, report=np.zeros(robots, bool),
                        demand_belief=rng.random((robots, 3)))
    rng = np.random.default_rng(seed + 1)
    rows = status_rows.table(ids, rng.random(robots) < 0.8, decision, packets, rng.random((robots, 3)),
                             rng.random(robots) < 0.5, rng.integers(0, 50, (robots, 3)))
    return ids, decision, packets, rows


@pytest.fixture(scope="session")
def status_batch():
    """Make a random batch's broadcasts and status rows: ``status_batch(seed, robots, width)``."""
    return _status_batch
