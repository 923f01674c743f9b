"""Experiment configs: every shipped one validates; bad values name their key."""
from __future__ import annotations

import pytest

from aita_tools.errors import UserError
from aita_tools.paths import CONFIG_DIR


@pytest.mark.parametrize("name", ["default.yaml", "exp1.yaml", "exp2.yaml", "exp3.yaml", "noise.yaml", "range.yaml"])
def test_shipped_configs_validate(experiment, name) -> None:
    from aita_tools.config_files import load_experiment

    exp = load_experiment(str(CONFIG_DIR / name), [])
    assert exp.run.robots >= 1


def test_default_is_experiment_1_with_40_daita_robots_at_p_noise_03(experiment) -> None:
    exp = experiment()
    assert (exp.run.robots, exp.run.allocator, exp.radio.p_noise, exp.run.target_processed) == (40, "daita", 0.3, 150)
    assert exp.demand.initial == (50.0, 0.0, 0.0) and exp.demand.increase == 5.0


@pytest.mark.parametrize("override, key", [
    ("radio.p_noise=1.5", "radio.p_noise"),
    ("radio.draws=all", "radio.draws"),
    ("run.robots=0", "run.robots"),
    ("run.allocator=ants", "run.allocator"),
    ("arena.dump=[9.0, 0.0]", "arena.dump"),
    ("robot.max_speed=-1", "robot.max_speed"),
    ("robot.avoidance=maybe", "robot.avoidance"),
    ("workforce.return_at=100", "workforce.return_at"),
    ("faults.fail_robots=[99]", "faults.fail_robots"),
    ("record.status_every=0", "record.status_every"),
    ("demand.period=0", "demand.period"),
])
def test_bad_values_name_the_key(experiment, override, key) -> None:
    with pytest.raises(UserError, match=f"config: {key}"):
        experiment(override)


def test_unknown_keys_are_rejected(experiment) -> None:
    with pytest.raises(UserError, match="unknown key 'robot.speed'"):
        experiment("robot.speed=3")
