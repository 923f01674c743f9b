"""SIGINT and SIGTERM for the commands that run something: the run stops cleanly, its
partial results are kept, and the command exits with the shell's status for the signal.

They are installed explicitly: a shell starts background jobs with SIGINT ignored, and
Python then never turns it into KeyboardInterrupt (``kill -INT`` would be ignored).
"""
from __future__ import annotations

import signal
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from types import FrameType

from aita_tools.errors import Interrupted

SIGNALS = (signal.SIGINT, signal.SIGTERM)


@dataclass
class StopRequest:
    """Which signal asked the run to stop (None: none yet), for loops that stop by themselves."""

    signum: int | None = None

    def check(self) -> None:
        """Raise :class:`Interrupted` if a signal arrived."""
        if self.signum is not None:
            raise Interrupted(self.signum)


@contextmanager
def stop_requests(raising: bool) -> Iterator[StopRequest]:
    """While inside: SIGINT/SIGTERM set the request (``raising``: and raise :class:`Interrupted`
    at once, for loops that hold no children to stop first). Restores the old handlers."""
    request = StopRequest()

    def handler(signum: int, frame: FrameType | None) -> None:
        first = request.signum is None
        request.signum = request.signum or signum
        if raising and first:
            raise Interrupted(signum)

    previous = {sig: signal.signal(sig, handler) for sig in SIGNALS}
    try:
        yield request
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
