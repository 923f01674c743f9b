"""Child processes that die with their parent and are stopped by PID, never by name."""
from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

_PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    # Runs in the child between fork and exec: the kernel sends SIGTERM when the parent dies.
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)


def spawn_python(args: Sequence[str], env: Mapping[str, str] | None = None, **popen: Any) -> subprocess.Popen[bytes]:
    """Start ``python ARGS`` with this venv's interpreter as a child that dies with us."""
    return subprocess.Popen(
        [sys.executable, *args],
        env=dict(os.environ if env is None else env),
        preexec_fn=_die_with_parent,
        **popen,
    )


def spawn_node(executable: str, args: Sequence[str], env: Mapping[str, str] | None = None,
               **popen: Any) -> subprocess.Popen[bytes]:
    """Start a node by its entry point (``world_node``, ``robot_node`` ...: the console scripts
    the packages install beside this interpreter, as ``ros2 run`` would), unbuffered, as a child
    that dies with us; ``env`` adds to (or overrides) our environment. Raises FileNotFoundError
    when the entry point is not installed."""
    path = Path(sys.executable).with_name(executable)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: the node executable is not installed (run bash tools/setup.sh)")
    return subprocess.Popen([str(path), *args], env={**os.environ, "PYTHONUNBUFFERED": "1", **(env or {})},
                            preexec_fn=_die_with_parent, **popen)


def spawn_remote(command: Sequence[str], **popen: Any) -> subprocess.Popen[bytes]:
    """Start a command that runs a node process on another host (a launch prefix and what it
    runs there), unbuffered, as a child that dies with us. Killing it need not stop the remote
    side: the remote process stops when this child's stdin closes."""
    return subprocess.Popen(list(command), env={**os.environ, "PYTHONUNBUFFERED": "1"},
                            preexec_fn=_die_with_parent, **popen)


def stop(process: subprocess.Popen[bytes], timeout_s: float = 5.0) -> int:
    """Stop one child by PID: SIGINT, then SIGTERM, then SIGKILL; returns its exit code."""
    for sig in (signal.SIGINT, signal.SIGTERM):
        if process.poll() is not None:
            return process.returncode
        process.send_signal(sig)
        try:
            return process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            continue
    process.kill()
    return process.wait()
