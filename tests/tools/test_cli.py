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


def _one_line_error(result: subprocess.CompletedProcess[str]) -> str:
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr
    return lines[0]


def test_a_binary_config_is_one_line(tmp_path) -> None:
    config = tmp_path / "binary.yaml"
    config.write_bytes(bytes(range(256)) * 4)
    assert "not a text file" in _one_line_error(_aita("run", str(config), "--engine", "inproc"))


def test_an_out_folder_that_cannot_be_made_is_one_line(tmp_path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    line = _one_line_error(_aita("run", "--engine", "inproc", "--steps", "5", "--out", str(blocker / "run")))
    assert "cannot create the run folder" in line


def test_plot_of_a_truncated_bag_is_one_line(tmp_path) -> None:
    out = tmp_path / "run"
    assert _aita("run", "--engine", "inproc", "--robots", "3", "--steps", "40", "--set", "run.target_processed=null",
                 "--out", str(out), "--quiet", "--no-figures").returncode == 0
    mcap = next((out / "bag").glob("*.mcap"))
    mcap.write_bytes(mcap.read_bytes()[:200])
    assert "cannot read the bag" in _one_line_error(_aita("plot", str(out)))


@pytest.mark.parametrize("args", [["model", "--robots", "50", "--seeds", "1", "--rounds", "60", "--json",
                                   "--no-figure"],
                                  ["run", "--engine", "inproc", "--robots", "3", "--steps", "30", "--quiet",
                                   "--no-figures", "--set", "run.target_processed=null"]])
def test_a_closed_pipe_ends_the_command_quietly(tmp_path, args: list[str]) -> None:
    """`aita ... | true`: the reader is gone before the first write; the command ends without a
    traceback, with the status a process killed by SIGPIPE has."""
    args = [*args, "--out", str(tmp_path / "out")]
    command = f"{sys.executable} -m aita_tools.cli {' '.join(args)}"
    result = subprocess.run(["bash", "-o", "pipefail", "-c", f"{command} | true"], capture_output=True, text=True,
                            timeout=120)
    assert "Traceback" not in result.stderr and "BrokenPipe" not in result.stderr, result.stderr
    assert result.returncode in (0, 141)
    again = command.replace(str(tmp_path / "out"), str(tmp_path / "again"))
    assert subprocess.run(["bash", "-c", again], capture_output=True, timeout=120).returncode == 0


def test_a_topic_nobody_publishes_is_one_line_after_the_wait() -> None:
    from aita_allocators.ros.dds import contain

    held = contain({})  # a domain of its own, loopback only (held until the test ends)
    result = _aita("topic", "echo", "/nobody/here", "--domain", str(held.domain_id), "--wait", "1")
    assert "/nobody/here is not on the graph (waited 1 s)" in _one_line_error(result)
    assert held.claim is not None
    held.claim.close()
