"""Reading config files: YAML with ``extends:`` (a base file merged underneath), and
``--set key=value`` overrides, and :func:`load_experiment`, which validates the result into
an :class:`~aita_sim.config.Experiment`. Every error names the file or the key."""
from __future__ import annotations

import copy
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import yaml

from aita_allocators.core.typed_config import ConfigError
from aita_sim.config import Experiment, experiment_from_mapping
from aita_tools.errors import UserError
from aita_tools.paths import CONFIG_DIR, config_path


def _merge(base: dict[str, Any], top: dict[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(base)
    for key, value in top.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def load(path: str | Path, _seen: tuple[Path, ...] = ()) -> dict[str, Any]:
    """The mapping of a config file, with its ``extends:`` chain merged in."""
    path = Path(path)
    if not path.is_file():
        raise UserError(f"config file not found: {path}")
    resolved = path.resolve()
    if resolved in _seen:
        raise UserError(f"{path}: extends itself (through {' -> '.join(str(p) for p in _seen)})")
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as error:
        raise UserError(f"{path}: not valid YAML: {error}".replace("\n", " ")) from None
    except UnicodeDecodeError:
        raise UserError(f"{path}: not a text file (a config is YAML)") from None
    if not isinstance(data, dict):
        raise UserError(f"{path}: must be a mapping of keys to values")
    base_name = data.pop("extends", None)
    if base_name is None:
        return data
    if not isinstance(base_name, str):
        raise UserError(f"{path}: extends: must be a file name")
    # Next to the extending file first, then among the project's configs.
    base_path = path.parent / base_name
    if not base_path.is_file():
        base_path = config_path(base_name)
    if not base_path.is_file():
        raise UserError(f"{path}: extends {base_name!r}, found neither next to it nor in {CONFIG_DIR}")
    base = load(base_path, _seen + (resolved,))
    return _merge(base, data)


def apply_overrides(data: dict[str, Any], overrides: Iterable[str]) -> dict[str, Any]:
    """A copy of ``data`` with each ``dotted.key=value`` applied; values are YAML
    (``--set aita.p_join=0.25``, ``--set model.robots=[10,20]``). The key must exist."""
    out = copy.deepcopy(data)
    for item in overrides:
        key, sep, text = item.partition("=")
        if not sep or not key:
            raise UserError(f"--set {item!r}: expected KEY=VALUE")
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError:
            raise UserError(f"--set {key}: value {text!r} is not valid YAML") from None
        node: Any = out
        parts = key.split(".")
        for depth, part in enumerate(parts[:-1]):
            if not isinstance(node, dict) or part not in node:
                raise UserError(f"--set {key}: unknown key {'.'.join(parts[:depth + 1])!r}")
            node = node[part]
        if not isinstance(node, dict) or parts[-1] not in node:
            raise UserError(f"--set {key}: unknown key {key!r}")
        node[parts[-1]] = value
    return out


def load_hosts(path: str | Path) -> dict[str, Any]:
    """The mapping of a hosts file (``aita run --hosts HOSTS.yaml``), unvalidated."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as error:
        raise UserError(f"--hosts {path}: cannot read it ({error.strerror})") from None
    except (yaml.YAMLError, UnicodeDecodeError):
        raise UserError(f"--hosts {path}: not a YAML file") from None
    if not isinstance(data, dict):
        raise UserError(f"--hosts {path}: must be a mapping (self: and hosts:)")
    return data


def load_experiment(config: str, overrides: list[str], allocator: str | None = None, robots: int | None = None,
                    seed: int | None = None, steps: int | None = None, hosts: str | None = None) -> Experiment:
    """Read, override and validate a config (and a hosts file, into ``ros.hosts``); errors
    name the key, and the hosts file for its own keys."""
    data = apply_overrides(load(config_path(config)), overrides)
    run = data.setdefault("run", {})
    for key, value in (("allocator", allocator), ("robots", robots), ("seed", seed), ("max_steps", steps)):
        if value is not None:
            run[key] = value
    if hosts is not None:
        data.setdefault("ros", {})["hosts"] = load_hosts(hosts)
    try:
        return experiment_from_mapping(data)
    except ConfigError as error:
        if hosts is not None and error.key.startswith("ros.hosts."):
            raise UserError(f"--hosts {hosts}: {str(error).removeprefix('ros.hosts.')}") from None
        raise UserError(f"config: {error}") from None
