"""``aita run``: one scenario through the in-process engine or the ROS 2 node set."""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from aita_tools.config_files import load_experiment
from aita_tools.errors import Interrupted, UserError
from aita_tools.interrupts import stop_requests


def default_out(exp: Any, engine: str) -> Path:
    """runs/<allocator>-<robots>r-s<seed>-<engine>-<time>."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    return Path("runs") / f"{exp.run.allocator}-{exp.run.robots}r-s{exp.run.seed}-{engine}-{stamp}"


def main(args: argparse.Namespace) -> int:
    """Run, then write the summary and the arena figure; print where they are."""
    from aita_sim import run_folder

    if args.hosts is not None and args.engine != "ros":
        raise UserError("--hosts places ROS node processes: use it with --engine ros")
    exp = load_experiment(args.config, args.set, args.allocator, args.robots, args.seed, args.steps, args.hosts)
    foxglove = None
    if args.foxglove is not None:
        if args.engine != "ros":
            raise UserError("--foxglove serves the ROS node set: use it with --engine ros")
        from aita_tools.launcher import FoxgloveAddress

        foxglove = FoxgloveAddress(args.foxglove_host, args.foxglove)
        foxglove.check_free()
    out = Path(args.out) if args.out else default_out(exp, args.engine)
    try:
        bag = run_folder.prepare(out, exp)
    except FileExistsError as error:
        raise UserError(str(error)) from None
    except OSError as error:
        raise UserError(f"--out {out}: cannot create the run folder ({error.strerror})") from None
    started = time.perf_counter()
    interrupted: Interrupted | None = None
    # SIGINT/SIGTERM stop the run; what ran is kept: the bag is finalised and summarised.
    with stop_requests(raising=args.engine == "inproc") as stop:
        try:
            if args.engine == "inproc":
                from aita_sim.engine import inproc
                from aita_sim.recording.writer_process import RecordingError

                try:
                    wall = inproc.run(exp, bag, progress=not args.quiet).wall_s
                except RecordingError as error:
                    raise UserError(f"{out}: {error}") from None
            else:
                from aita_tools.launcher import run_ros

                wall = run_ros(exp, out, progress=not args.quiet, stop_request=stop, foxglove=foxglove)
        except Interrupted as error:
            interrupted, wall = error, time.perf_counter() - started
    if interrupted is not None:
        try:
            summary = run_folder.write_summary(out, exp, args.engine, wall, interrupted=True)
        except Exception:  # noqa: BLE001 - stopped before the bag held anything
            summary = None
        reached = f" at step {summary['steps']}" if summary else ""
        print(f"aita run: interrupted{reached}; partial run in {out}", file=sys.stderr)
        return interrupted.exit_code
    from aita_sim.analysis.summary import read_series

    series = read_series(bag)  # once, for the summary and the time-series figure
    summary = run_folder.write_summary(out, exp, args.engine, wall, series=series)
    figures = []
    if not args.no_figures:
        from aita_tools.figures.arena import arena_from_bag
        from aita_tools.figures.timeseries import timeseries_from_bag

        figures = [arena_from_bag(bag, out / run_folder.FIGURES / "arena.png"),
                   timeseries_from_bag(bag, out / run_folder.FIGURES / "timeseries.png", series)]
    print(json.dumps(summary, indent=2))
    print(f"run folder: {out}", file=sys.stderr)
    for figure in figures:
        print(f"figure: {figure}", file=sys.stderr)
    return 0
