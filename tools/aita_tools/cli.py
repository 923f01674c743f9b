"""The ``aita`` command: one entry point with a subcommand per job.

Subcommands stay thin: they parse options, then call the module that does the work,
imported lazily so ``aita --help`` is instant and a ROS-free job never loads rclpy.
"""
from __future__ import annotations

import argparse
import os
import signal
import sys
from collections.abc import Callable, Sequence
from typing import NoReturn

from aita_tools.errors import UserError

Handler = Callable[[argparse.Namespace], int]


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line and exit 2, as promised to users."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _smoke(args: argparse.Namespace) -> int:
    from aita_tools import smoke

    return smoke.main(messages=args.messages, timeout_s=args.timeout)


def _run(args: argparse.Namespace) -> int:
    from aita_tools import run_command

    return run_command.main(args)


def _plot(args: argparse.Namespace) -> int:
    from pathlib import Path

    from aita_tools.figures.arena import animation_from_bag, arena_from_bag

    if len(args.target) > 1 and all((Path(t) / "results.json").is_file() for t in args.target):
        # Several sweeps of the same allocators: their world models side by side, and what each
        # mechanism alone does where a sweep switches them on one at a time.
        from aita_tools.figures.models import ablation, experiment_of, model_comparison
        from aita_tools.report_command import load_sweep

        sweeps = [Path(t) for t in args.target]
        names = args.labels.split(",") if args.labels else [s.name.removeprefix("sweep-") for s in sweeps]
        if len(names) != len(sweeps):
            raise UserError(f"--labels: {len(names)} labels for {len(sweeps)} sweeps")
        figure = Path(args.out) if args.out else sweeps[0] / "figures" / "models.png"
        figure.parent.mkdir(parents=True, exist_ok=True)
        print(model_comparison(sweeps, names, figure))
        for sweep in sweeps:
            if any(experiment_of(r) not in ("exp1", "exp2") for r in load_sweep(sweep)[0]):
                (sweep / "figures").mkdir(exist_ok=True)
                print(ablation(sweep, sweep / "figures" / "ablation.png"))
        return 0
    if len(args.target) > 1:
        from aita_tools.figures.compare import compare_runs

        figure = Path(args.out) if args.out else Path(args.target[0]).parent / "compare.png"
        print(compare_runs([Path(t) for t in args.target], figure))
        return 0
    folder = Path(args.target[0])
    if (folder / "results.json").is_file():
        from aita_tools.figures.sweep import plot_sweep
        from aita_tools.report_command import load_sweep

        rows, config = load_sweep(folder)
        out: Path | None = None
        if args.only:
            # One experiment of a combined sweep: the runs whose configuration label matches.
            wanted = [w for w in args.only.split(",") if w]
            rows = [r for r in rows if any(w in r["label"] for w in wanted)
                    and not any(x and x in r["label"] for x in (args.exclude or "").split(","))]
            out = Path(args.out) if args.out else folder / "figures-subset"
        for figure in plot_sweep(folder, rows, float(config.get("run", {}).get("dt", 0.1)), out):
            print(figure)
        return 0
    # A run folder, or a bag folder inside one (the run's bag, or one `aita bag recover` wrote).
    bag = folder if (folder / "metadata.yaml").is_file() else folder / "bag"
    if not (bag / "metadata.yaml").is_file():
        raise UserError(f"{folder}: not a run folder (no bag/metadata.yaml)")
    folder = bag.parent
    if not (folder / "config.yaml").is_file():
        raise UserError(f"{bag}: no config.yaml beside the bag (the figures need the run's arena)")
    from aita_tools.figures.timeseries import timeseries_from_bag

    name = "arena.png" if args.step is None else f"arena_step{args.step}.png"
    print(arena_from_bag(bag, folder / "figures" / name, args.step))
    print(timeseries_from_bag(bag, folder / "figures" / "timeseries.png"))
    if (folder / "logs" / "memory.csv").is_file():
        from aita_tools.figures.compare import memory_over_time

        print(memory_over_time(folder / "logs" / "memory.csv", folder / "figures" / "memory.png"))
    if args.gif:
        print(animation_from_bag(bag, folder / "figures" / "run.gif", args.fps, max(1, args.every)))
    return 0


def _bench(args: argparse.Namespace) -> int:
    from aita_tools import bench_command

    return bench_command.main(args)


def _lazy(name: str) -> Handler:
    def handler(args: argparse.Namespace) -> int:
        from aita_tools import inspect_commands

        return int(getattr(inspect_commands, name)(args))

    return handler


def _bag(args: argparse.Namespace) -> int:
    if args.action == "play":
        from aita_tools.bag_play import bag_play

        return bag_play(args)
    if args.action == "recover":
        from aita_tools.bag_recover import bag_recover

        return bag_recover(args)
    from aita_tools.inspect_commands import bag_info

    return bag_info(args)


def _metrics(args: argparse.Namespace) -> int:
    from aita_tools import metrics_command

    return metrics_command.main(args)


def _sweep(args: argparse.Namespace) -> int:
    from aita_tools import sweep_command

    return sweep_command.main(args)


def _report(args: argparse.Namespace) -> int:
    from aita_tools import report_command

    return report_command.main(args)


def _model(args: argparse.Namespace) -> int:
    from aita_tools import model_command

    return model_command.main(args)


def build_parser() -> argparse.ArgumentParser:
    """The full command-line grammar of ``aita``."""
    parser = _Parser(
        prog="aita",
        description="Task allocation in robot swarms: run, record, inspect and compare allocators.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    def add(name: str, help_text: str, handler: Handler) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(handler=handler)
        return p

    run = add("run", "Run one scenario with the ROS 2 node set or the in-process engine.", _run)
    run.add_argument("config", nargs="?", default="default.yaml",
                     help="experiment config (YAML; a name is looked up in configs/; default: default.yaml)")
    run.add_argument("--engine", choices=["ros", "inproc"], default="ros",
                     help="ros: the ROS 2 node set (default); inproc: the fast in-process engine")
    run.add_argument("--allocator", help="allocator name (caita, daita, gta, psi, rnd, threshold, cbaa, "
                                         "nest_auction, daita_sigmoid, daita_confirmed, daita_plus)")
    run.add_argument("--robots", type=int, help="number of robots")
    run.add_argument("--seed", type=int, help="random seed")
    run.add_argument("--steps", type=int, help="stop after this many steps at most")
    run.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a config value")
    run.add_argument("--out", help="run folder to write (default: runs/<allocator>-<robots>r-s<seed>-...)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument("--no-figures", action="store_true", help="skip the arena figure")
    run.add_argument("--foxglove", type=int, metavar="PORT",
                     help="serve the live run to the Foxglove app (its WebSocket protocol) on this port")
    run.add_argument("--foxglove-host", default="127.0.0.1", metavar="HOST",
                     help="address the Foxglove server listens on (default 127.0.0.1: this host only)")
    run.add_argument("--hosts", metavar="HOSTS.yaml",
                     help="run robot processes on other hosts (self: {address}, hosts: [{name, address, launch, "
                          "robots}]); DDS reaches those addresses only")

    model = add("model", "Cornejo's abstract model: convergence of AITA without an arena.", _model)
    from aita_tools import model_command

    model_command.add_arguments(model)
    metrics = add("metrics", "Compute every metric of a recorded run from its bag (CSV + JSON).", _metrics)
    metrics.add_argument("bag", help="run folder or bag folder")
    metrics.add_argument("--out", help="folder for the metric files (default: RUN/metrics)")
    metrics.add_argument("--target", type=int, help="resources that count as completion (default: the run's)")
    plot = add("plot", "Draw figures of a run (arena, or a GIF with --gif), of a sweep, or compare runs.", _plot)
    plot.add_argument("target", nargs="+", help="run folder or sweep folder; several run folders: a comparison; "
                                                "several sweeps: their world models side by side")
    plot.add_argument("--out", help="comparison figure to write (default: compare.png beside the first run); "
                      "with --only: the folder for the subset's figures")
    plot.add_argument("--only", help="sweep: only runs whose configuration label contains this (or any of "
                      "several, comma separated), e.g. one experiment of configs/thesis.yaml")
    plot.add_argument("--exclude", help="sweep, with --only: leave out labels containing this (comma separated)")
    plot.add_argument("--labels", help="several sweeps: their names in the figure, comma separated "
                                       "(default: the folder names)")
    plot.add_argument("--step", type=int, help="snapshot nearest this step (default: the last)")
    plot.add_argument("--gif", action="store_true", help="also render an animation of the run")
    plot.add_argument("--fps", type=int, default=10, help="GIF frames per second")
    plot.add_argument("--every", type=int, default=1, help="GIF: use every n-th snapshot")
    sweep = add("sweep", "Run an experiment grid (allocators x robots x noise x range x seeds) on Dask.", _sweep)
    sweep.add_argument("config", help="experiment config with a sweep section (a name is looked up in configs/)")
    from aita_tools import sweep_command

    sweep_command.add_arguments(sweep)
    report = add("report", "Write a Markdown report (settings, tables, figures) of a sweep.", _report)
    report.add_argument("sweep", help="sweep folder")
    bench = add("bench", "Measure the engines' speed; prints JSON with --json.", _bench)
    from aita_tools import bench_command

    bench_command.add_arguments(bench)

    from aita_tools import inspect_commands as inspect

    topic = add("topic", "Inspect live topics (like 'ros2 topic').", _lazy("topic"))
    topic.add_argument("action", choices=["list", "info", "echo", "hz"])
    topic.add_argument("name", nargs="?", help="topic name")
    topic.add_argument("-t", "--show-types", action="store_true", help="list: show types")
    topic.add_argument("--count", type=int, default=1, help="echo: messages to print")
    topic.add_argument("--duration", type=float, default=5.0, help="echo/hz: seconds to listen at most")
    topic.add_argument("--wait", type=float, default=10.0,
                       help="info/echo/hz: seconds to wait for the topic to appear on the graph")
    inspect.add_domain_argument(topic)
    node = add("node", "Inspect live nodes (like 'ros2 node').", _lazy("node_list"))
    node.add_argument("action", choices=["list"])
    inspect.add_domain_argument(node)
    bag = add("bag", "Inspect, replay or recover a recorded bag (like 'ros2 bag info|play').", _bag)
    bag.add_argument("action", choices=["info", "play", "recover"])
    bag.add_argument("bag", help="bag folder, or a run folder")
    bag.add_argument("--rate", type=float, default=1.0, help="play: speed-up of simulated time")
    bag.add_argument("--topics", nargs="*", help="play: only these topics")
    bag.add_argument("--limit", type=int, help="play: stop after this many messages")
    bag.add_argument("--out", help="recover: folder for the recovered bag (default: BAG-recovered)")
    bag.add_argument("--wait-for", type=int, default=0, metavar="N",
                     help="play: wait until N subscriptions (ROS readers and Foxglove channels) have matched")
    bag.add_argument("--wait", type=float, default=10.0, metavar="SECONDS",
                     help="play: wait at most this long for subscribers before playing (default 10)")
    bag.add_argument("--foxglove", type=int, metavar="PORT", help="play: also serve the replay to the Foxglove app")
    bag.add_argument("--foxglove-host", default="127.0.0.1", metavar="HOST",
                     help="play: address the Foxglove server listens on (default 127.0.0.1)")
    inspect.add_domain_argument(bag)

    smoke = add("smoke", "Start two ROS 2 processes and prove that custom messages and the report service flow.",
                _smoke)
    smoke.add_argument("--messages", type=int, default=20, help="status messages to exchange")
    smoke.add_argument("--timeout", type=float, default=30.0, help="give up after this many seconds")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``aita`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code = int(args.handler(args) or 0)
        sys.stdout.flush()
        return code
    except UserError as error:
        print(f"aita {args.command}: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"aita {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (`aita metrics RUN | head -3`): end quietly, as head users expect;
        # point stdout at /dev/null so the interpreter's last flush does not fail again.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 128 + signal.SIGPIPE


if __name__ == "__main__":
    sys.exit(main())
