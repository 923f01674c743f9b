"""Compile the kernels ahead of the first runs (``bash tools/setup.sh`` runs this whenever the
compiled packages' sources changed): numba caches a kernel on disk per argument types, and a
run that meets a kernel or a type not cached yet compiles it, in every process that needs it.
On a fresh machine the first node set of an allocator spent 6-13 s compiling before its first
step and ran at 14-93 steps/s; its next runs 2.5 s and 210-230. Every allocator runs a few
steps of a small swarm in-process (recorded) and as a node set, which leaves every kernel and
type the default runs use in the caches.

``python -m aita_tools.warm_caches [--allocator NAME ...]``; a line per allocator on stderr.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import sys
import tempfile
import time
from pathlib import Path

STEPS = 30
ROBOTS = 8


def warm(allocator: str, folder: Path) -> None:
    """A few recorded steps of ``allocator`` in-process, then as a node set."""
    from aita_sim import run_folder
    from aita_sim.engine import inproc
    from aita_tools.config_files import load_experiment
    from aita_tools.launcher import run_ros

    exp = load_experiment("default.yaml", ["run.target_processed=null"], allocator=allocator, robots=ROBOTS,
                          steps=STEPS)
    inproc.run(exp, run_folder.prepare(folder / "inproc", exp), progress=False)
    run_folder.prepare(folder / "ros", exp)
    said = io.StringIO()
    try:
        with contextlib.redirect_stderr(said):  # the launcher's line about the run's ROS domain
            run_ros(exp, folder / "ros", progress=False)
    except BaseException:
        sys.stderr.write(said.getvalue())
        raise


def main(argv: list[str] | None = None) -> int:
    """Warm every registered allocator's kernels (or the named ones)."""
    from aita_allocators.algorithms import available

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--allocator", action="append", help="only this allocator (repeatable)")
    args = parser.parse_args(argv)
    names = args.allocator or sorted(available())
    for i, name in enumerate(names, 1):
        started = time.perf_counter()
        with tempfile.TemporaryDirectory(prefix="aita-warm-") as tmp:
            warm(name, Path(tmp))
        print(f"[setup] compiled {name} ({i}/{len(names)}) in {time.perf_counter() - started:.0f} s", file=sys.stderr,
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
