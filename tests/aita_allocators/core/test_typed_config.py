"""Typed config building: types, literals, unknown and missing keys, nested names."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import pytest

from aita_allocators.core.typed_config import ConfigError, build, require


@dataclass(frozen=True)
class Inner:
    rate: float
    kind: Literal["a", "b"]

    def validate(self, prefix: str) -> None:
        require(self.rate >= 0, f"{prefix}.rate", "must be >= 0")


@dataclass(frozen=True)
class Outer:
    count: int
    pair: tuple[float, float]
    maybe: int | None
    inner: Inner


GOOD = {"count": 3, "pair": [1, 2.5], "maybe": None, "inner": {"rate": 1, "kind": "a"}}


def test_a_good_mapping_builds_with_converted_types() -> None:
    built = build(Outer, GOOD, "top")
    assert built == Outer(3, (1.0, 2.5), None, Inner(1.0, "a"))


@pytest.mark.parametrize("change, key", [
    ({"count": "3"}, "top.count"),
    ({"count": True}, "top.count"),
    ({"pair": [1]}, "top.pair"),
    ({"inner": {"rate": 1, "kind": "c"}}, "top.inner.kind"),
    ({"inner": {"rate": -1, "kind": "a"}}, "top.inner.rate"),
    ({"inner": {"rate": 1, "kind": "a", "extra": 0}}, "top.inner.extra"),
    ({"extra": 1}, "top.extra"),
])
def test_errors_name_the_key(change, key) -> None:
    with pytest.raises(ConfigError) as error:
        build(Outer, {**GOOD, **change}, "top")
    assert error.value.key == key


def test_missing_key_is_named() -> None:
    data = dict(GOOD)
    del data["maybe"]
    with pytest.raises(ConfigError, match="top.maybe: missing"):
        build(Outer, data, "top")
