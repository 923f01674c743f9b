"""Removing the shared-memory files a killed run left: only this run's, never a live one's."""
from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from aita_tools import shm


@pytest.fixture
def names() -> Iterator[list[str]]:
    """Fresh /dev/shm names this test may create; removed afterwards."""
    made: list[str] = []
    yield made
    for name in made:
        Path("/dev/shm", name).unlink(missing_ok=True)


def _create(names: list[str], tag: str) -> str:
    name = f"fastrtps_aita_test_{os.getpid()}_{tag}"
    Path("/dev/shm", name).write_bytes(b"\0" * 64)
    names.append(name)
    return name


def test_only_unheld_files_made_since_the_start_go(names: list[str]) -> None:
    older = _create(names, "older")
    before = shm.shm_files()
    left = _create(names, "left")
    held = _create(names, "held")
    with open(f"/dev/shm/{held}", "rb"):
        removed = shm.clean_shm(before)
    assert left in removed and not Path("/dev/shm", left).exists()
    assert Path("/dev/shm", older).exists() and Path("/dev/shm", held).exists()


def test_a_file_made_while_the_holders_are_looked_for_stays(names: list[str], monkeypatch) -> None:
    """Another run's process creating its file after its /proc entry was read holds it, but the
    scan missed that: the file must not count as left behind."""
    before = shm.shm_files()
    scan = shm.held_shm_files
    handles = []

    def racing_scan() -> set[str]:
        seen = scan()
        name = _create(names, "racing")
        handles.append(open(f"/dev/shm/{name}", "rb"))  # its creator holds it from now on
        return seen

    monkeypatch.setattr(shm, "held_shm_files", racing_scan)
    try:
        shm.clean_shm(before)
        assert Path("/dev/shm", names[0]).exists()
    finally:
        for handle in handles:
            handle.close()
