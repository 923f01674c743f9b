"""Config files: extends, overrides, and errors that name the file or the key."""
from __future__ import annotations

from pathlib import Path

import pytest

from aita_tools import config_files
from aita_tools.errors import UserError


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def test_extends_merges_the_base_underneath(tmp_path: Path) -> None:
    write(tmp_path / "base.yaml", "a: {x: 1, y: 2}\nb: 3\n")
    top = write(tmp_path / "top.yaml", "extends: base.yaml\na: {y: 5}\n")
    assert config_files.load(top) == {"a": {"x": 1, "y": 5}, "b": 3}


def test_overrides_parse_yaml_values_and_reject_unknown_keys() -> None:
    data = {"aita": {"p_join": 0.5}, "model": {"robots": [1]}}
    out = config_files.apply_overrides(data, ["aita.p_join=0.25", "model.robots=[10, 20]"])
    assert out == {"aita": {"p_join": 0.25}, "model": {"robots": [10, 20]}}
    assert data["aita"]["p_join"] == 0.5  # the input is untouched
    with pytest.raises(UserError, match="unknown key 'aita.p_jion'"):
        config_files.apply_overrides(data, ["aita.p_jion=1"])
    with pytest.raises(UserError, match="expected KEY=VALUE"):
        config_files.apply_overrides(data, ["aita.p_join"])


def test_broken_files_name_the_file(tmp_path: Path) -> None:
    with pytest.raises(UserError, match="not found"):
        config_files.load(tmp_path / "missing.yaml")
    bad = write(tmp_path / "bad.yaml", "a: [1, 2\n")
    with pytest.raises(UserError, match="bad.yaml: not valid YAML"):
        config_files.load(bad)
    loop = write(tmp_path / "loop.yaml", "extends: loop.yaml\n")
    with pytest.raises(UserError, match="extends itself"):
        config_files.load(loop)


def test_a_config_outside_configs_extends_the_project_default(tmp_path: Path) -> None:
    mine = write(tmp_path / "mine.yaml", "extends: default.yaml\nrun: {robots: 7}\n")
    data = config_files.load(mine)
    assert data["run"]["robots"] == 7 and "radio" in data


def test_a_missing_base_names_the_file_that_extends(tmp_path: Path) -> None:
    mine = write(tmp_path / "mine.yaml", "extends: nowhere.yaml\n")
    with pytest.raises(UserError, match=r"mine.yaml: extends 'nowhere.yaml', found neither next to it"):
        config_files.load(mine)
