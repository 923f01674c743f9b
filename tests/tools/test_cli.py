"""The aita command's help and error paths: one line, non-zero exit, never a traceback."""
from __future__ import annotations

import subprocess
import sys

import pytest

from aita_tools.cli import build_parser

SUBCOMMANDS = ["run", "model", "metrics", "plot", "sweep", "report", "bench", "topic", "node", "bag", "smoke"]


def _aita(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "aita_tools.cli", *args], capture_output=True, text=True, timeout=60)


def test_top_level_help_lists_every_subcommand() -> None:
    result = _aita("--help")
    assert result.returncode == 0
    for name in SUBCOMMANDS:
        assert name in result.stdout


@pytest.mark.parametrize("name", SUBCOMMANDS)
def test_every_subcommand_has_help(name: str) -> None:
    result = _aita(name, "--help")
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("usage: aita " + name)


@pytest.mark.parametrize("args", [
    ["--no-such-option"],
    ["run", "--no-such-option"],
    ["run", "--robots", "many"],
    ["run", "--engine", "warp"],
    ["topic", "explode"],
    ["frobnicate"],
    [],
])
def test_bad_usage_is_one_line_and_exit_2(args: list[str]) -> None:
    result = _aita(*args)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "error:" in lines[0] and "Traceback" not in result.stderr


def test_parser_is_importable_without_ros() -> None:
    # Building the grammar must not import rclpy: `aita --help` stays instant.
    code = "import sys, aita_tools.cli as c; c.build_parser(); print('rclpy' in sys.modules)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.stdout.strip() == "False"


def test_parser_accepts_the_documented_run_line() -> None:
    args = build_parser().parse_args(["run", "configs/exp1.yaml", "--engine", "inproc", "--allocator", "psi",
                                      "--robots", "40", "--seed", "3", "--steps", "100", "--set", "p_noise=0",
                                      "--out", "/tmp/x"])
    assert (args.engine, args.allocator, args.robots, args.seed, args.steps) == ("inproc", "psi", 40, 3, 100)
    assert args.set == ["p_noise=0"]
