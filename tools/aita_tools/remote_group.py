"""``remote_group``: one robot process of a node set across hosts, on the host that runs it.

The launcher starts it through the host's launch prefix (``ssh robot-b remote_group ...``)
and writes one line on its stdin: the run's config, key, ROS domain and this host's DDS
profile. It puts them in a private folder (0700, removed at the end), starts ``robot_node``
on them, and stops it when its stdin closes: the launcher stopping the run, or the link to the
launcher gone (an ssh session ended). On the way out it prints the robot process's dropped-
message counts on stdout, where the launcher collects them into the run folder.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import sys
import tempfile
import threading
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import yaml

from aita_allocators.ros.dds import PROFILE_VARIABLE
from aita_allocators.ros.pinning import REJECTED_DIR
from aita_allocators.ros.seal import KEY_FILE
from aita_tools.processes import spawn_node, stop
from aita_tools.shm import clean_shm, shm_files

# The line that carries a process's counts back (``REJECTED {"topic": n, ...}``).
REJECTED_LINE = "REJECTED "


@dataclass(frozen=True)
class Bundle:
    """What a remote robot process needs from the launcher's host."""

    config: str  # the run's config.yaml
    key: str  # the run's key, hex
    domain: int  # the run's ROS domain
    profile: str  # this host's Fast DDS profile (XML)

    def to_line(self) -> bytes:
        """One JSON line for the agent's stdin."""
        return json.dumps(asdict(self)).encode() + b"\n"

    @staticmethod
    def from_line(line: bytes) -> Bundle:
        """Parse :meth:`to_line`'s output (raises ValueError on anything else)."""
        data = json.loads(line)
        if not isinstance(data, dict) or set(data) != {"config", "key", "domain", "profile"}:
            raise ValueError("not a remote group bundle")
        return Bundle(config=str(data["config"]), key=str(data["key"]), domain=int(data["domain"]),
                      profile=str(data["profile"]))


def _unpack(bundle: Bundle, robots: list[int], folder: Path) -> list[str]:
    """Write the run's files into ``folder``; the robot node's arguments."""
    config = folder / "config.yaml"
    config.write_text(bundle.config)
    fd = os.open(folder / KEY_FILE, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "wb") as handle:
        handle.write(bytes.fromhex(bundle.key))
    (folder / "fastdds.xml").write_text(bundle.profile)
    params: dict[str, Any] = {f"robot_{r}": {"ros__parameters": {"config_file": str(config), "robot_id": r}}
                              for r in robots}
    (folder / "ros_params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    return ["--config", str(config), "--robots", ",".join(map(str, robots)),
            "--ros-args", "--params-file", str(folder / "ros_params.yaml"), "--log-level", "warn"]


def main(argv: list[str] | None = None) -> int:
    """Run one remote robot process until stdin closes."""
    parser = argparse.ArgumentParser(description="A robot process of a node set across hosts (started by aita run "
                                                 "--hosts; reads the run on stdin).")
    parser.add_argument("--robots", required=True, help="the robots of this process, comma separated")
    args = parser.parse_args(argv)
    try:
        robots = [int(r) for r in args.robots.split(",")]
        bundle = Bundle.from_line(sys.stdin.buffer.readline())
    except ValueError as error:
        print(f"remote_group: error: {error}", file=sys.stderr)
        return 2
    folder = Path(tempfile.mkdtemp(prefix="aita-remote-"))  # 0700
    before = shm_files()
    try:
        node_args = _unpack(bundle, robots, folder)
        os.environ.update({"ROS_DOMAIN_ID": str(bundle.domain), PROFILE_VARIABLE: str(folder / "fastdds.xml")})
        child = spawn_node("robot_node", node_args)
        done = threading.Event()

        def end(*_: Any) -> None:
            done.set()

        signal.signal(signal.SIGTERM, end)
        signal.signal(signal.SIGINT, end)

        def watch_stdin() -> None:
            sys.stdin.buffer.read()  # returns at EOF: the launcher is done with us, or gone
            done.set()

        threading.Thread(target=watch_stdin, daemon=True).start()
        while not done.wait(0.2):
            if child.poll() is not None:
                break
        code = stop(child)
        for path in sorted((folder / REJECTED_DIR).glob("*.json")):
            print(REJECTED_LINE + path.read_text(), flush=True)
        return code
    finally:
        shutil.rmtree(folder, ignore_errors=True)
        clean_shm(before)


if __name__ == "__main__":
    sys.exit(main())
