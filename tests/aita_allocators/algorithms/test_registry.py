"""Allocators are found by name, and their parameters come from the config, validated."""
from __future__ import annotations

import pytest

from aita_allocators.algorithms import available, make_params
from aita_allocators.core.typed_config import ConfigError


def test_every_allocator_of_the_spec_is_available() -> None:
    assert {"caita", "daita", "rnd", "gta", "psi", "threshold"} <= set(available())


def test_every_default_section_builds(default_config) -> None:
    for name in available():
        make_params(name, default_config["allocators"][name], default_config["aita"])


@pytest.mark.parametrize("name, section, key", [
    ("rnd", {"period": 0}, "allocators.rnd.period"),
    ("rnd", {"period": 600, "speed": 3}, "allocators.rnd.speed"),
    ("gta", {"variant": "hungry"}, "allocators.gta.variant"),
    ("caita", {"report_period": "soon", "report_interval": 5}, "allocators.caita.report_period"),
])
def test_bad_sections_name_the_key(default_config, name, section, key) -> None:
    with pytest.raises(ConfigError) as error:
        make_params(name, section, default_config["aita"])
    assert error.value.key == key


def test_bad_aita_probability_names_the_key(default_config) -> None:
    aita = {**default_config["aita"], "p_join": 1.5}
    with pytest.raises(ConfigError, match=r"allocators.daita.aita.p_join"):
        make_params("daita", {}, aita)


def test_unknown_allocator() -> None:
    with pytest.raises(ConfigError, match="unknown allocator 'ants'"):
        make_params("ants", {})
