"""``aita bench``: how fast the engines step, as JSON (a benchmark, not a test).

In-process cases: every allocator at 40, 1,000 and 10,000 robots (avoidance on; at 1,000 and
10,000 the allocators that gossip with ``gossip: own_status``, the variant whose step does not
grow with the swarm, and at 40 with both gossips), DAITA and RND at 100, in arenas grown at
equal density (arena scaled by sqrt(N / 40), resources by N / 40). Recording is off: this
measures stepping; one more row measures DAITA at 40 robots recording its bag as a run does,
beside the same unrecorded. Node-set cases (``--engine ros``): every allocator at 40 robots
and DAITA at 100, all nodes live, the recorder on.

Each case is measured ``--repeat`` times (in-process: consecutive blocks of one run; node set:
whole runs) and its row gives the median, with every run's speed beside it: this host's speed
swings by up to two on a shared machine, within minutes, and one run can land in a dip.
Every row names ``host_steal``, the share of the machine's CPU time its hypervisor took
meanwhile (:mod:`aita_tools.host_steal`), where those swings come from.
"""
from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import time
from pathlib import Path
from typing import Any

from aita_tools import host_steal
from aita_tools.config_files import load, load_experiment
from aita_tools.errors import UserError
from aita_tools.paths import config_path

Case = tuple[int, str, tuple[str, ...]]  # robots, allocator, the case's own overrides

# The swarm sizes measured beyond 40 robots.
LARGE_SWARMS = (1000, 10000)


def gossiping() -> set[str]:
    """The allocators whose config section offers ``gossip`` (whole-table or own-status)."""
    sections = load(config_path("default.yaml")).get("allocators", {})
    return {name for name, section in sections.items() if isinstance(section, dict) and "gossip" in section}


def inproc_cases() -> list[Case]:
    """The in-process cases: every registered allocator at 40 robots (the gossiping ones with
    own-status gossip too), DAITA and RND at 100, every allocator at 1,000 and 10,000
    (own-status gossip where it gossips: the whole table grows with N by what it is), and
    DAITA's own-status gossip at each size with the radio's ``receivers`` draws (the radio's
    pair draws grow with the senders in range of each receiver)."""
    from aita_allocators.algorithms import available

    names, talking = sorted(available()), gossiping()
    own = {name: (f"allocators.{name}.gossip=own_status",) if name in talking else () for name in names}
    by_receivers = (*own["daita"], "radio.draws=receivers")
    return [*((40, name, ()) for name in names), *((40, name, own[name]) for name in names if name in talking),
            (100, "daita", ()), (100, "rnd", ()),
            *((robots, name, own[name]) for robots in LARGE_SWARMS for name in names),
            *((robots, "daita", by_receivers) for robots in (40, *LARGE_SWARMS))]


def ros_cases(args: Any) -> list[tuple[int, str]]:
    """The node-set cases: every allocator at 40 robots and DAITA at 100, or what
    ``--robots`` / ``--allocator`` choose."""
    from aita_allocators.algorithms import available

    if args.robots:
        sizes = _sizes(args.robots)
        return [(robots, args.allocator or "daita") for robots in sizes]
    if args.allocator:
        return [(40, args.allocator), (100, args.allocator)]
    return [*((40, name) for name in sorted(available())), (100, "daita")]


def _sizes(text: str) -> list[int]:
    try:
        return [int(v) for v in text.split(",")]
    except ValueError:
        raise UserError(f"--robots: expected comma-separated integers, got {text!r}") from None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``aita bench``."""
    parser.add_argument("--engine", choices=["inproc", "ros"], default="inproc", help="engine to measure")
    parser.add_argument("--robots", help="only these swarm sizes, comma separated")
    parser.add_argument("--allocator", help="only this allocator")
    parser.add_argument("--steps", type=int, default=None, help="measured steps per case (default: by size)")
    parser.add_argument("--repeat", type=int, default=3,
                        help="runs per case; a row gives their median and lists each (default: 3)")
    parser.add_argument("--json", action="store_true", help="one JSON object per case on stdout")
    parser.add_argument("--out", default="runs/bench", help="folder for bench.json")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a config value in every case (e.g. allocators.daita.gossip=own_status)")


def scaled(robots: int, allocator: str, steps: int, overrides: tuple[str, ...] = ()) -> list[str]:
    """Overrides for a swarm of ``robots`` at the default density (then ``overrides``)."""
    factor = math.sqrt(robots / 40)
    return [f"run.robots={robots}", f"run.allocator={allocator}", f"arena.scale={factor:.6f}",
            f"arena.resources={int(2000 * robots / 40)}", "run.target_processed=null", f"run.max_steps={steps + 10}",
            *overrides]


def _percent(share: float | None) -> str:
    return "unknown" if share is None else f"{100 * share:.0f} %"


def _with_overrides(row: dict[str, Any], overrides: tuple[str, ...]) -> dict[str, Any]:
    """A result row, naming the overrides it was measured with (if any)."""
    return {**row, "set": list(overrides)} if overrides else row


def measure_inproc(robots: int, allocator: str, steps: int, overrides: tuple[str, ...] = (),
                   repeat: int = 1) -> dict[str, Any]:
    """Steps per second of the in-process engine after a short warm-up: the median of
    ``repeat`` consecutive runs of ``steps`` steps (each listed in ``runs_steps_per_s``)."""
    from aita_sim.engine.inproc import Simulation

    exp = load_experiment("default.yaml", scaled(robots, allocator, steps * repeat, overrides))
    sim = Simulation(exp)
    for _ in range(min(50, steps)):
        sim.step()
    runs, steals = [], []
    cpu = host_steal.read()
    for _ in range(repeat):
        run_cpu = host_steal.read()
        started = time.perf_counter()
        for _ in range(steps):
            sim.step()
        runs.append(steps / (time.perf_counter() - started))
        steals.append(host_steal.steal_share(run_cpu, host_steal.read()))
    steal = host_steal.steal_share(cpu, host_steal.read())
    speed = statistics.median(runs)
    return _with_overrides({"engine": "inproc", "robots": robots, "allocator": allocator, "steps": steps,
                            "steps_per_s": round(speed, 1), "robot_steps_per_s": round(speed * robots, 1),
                            "us_per_robot_step": round(1e6 / (speed * robots), 2),
                            "runs_steps_per_s": [round(v, 1) for v in runs],
                            "avoidance": exp.world.robot.avoidance, "host_steal": steal,
                            "runs_host_steal": steals}, overrides)


def measure_recorded(robots: int, allocator: str, steps: int, overrides: tuple[str, ...] = ()) -> dict[str, Any]:
    """Steps per second of the in-process engine writing its bag as a run does (statuses every
    ``record.status_every`` steps), beside the same steps unrecorded: the share recording keeps.

    The two runs (same config and seed) advance in turns, a quarter of the steps at a time
    (at least ``record.batch_steps``), so that the host's speed, which drifts on a shared
    machine, is the same for both. A recorded turn ends when its last batch is in the bag:
    a writer process's work counts where it is not done beside the stepping."""
    import tempfile

    from aita_sim.engine.inproc import Simulation
    from aita_sim.engine.step_recorder import StepRecorder

    exp = load_experiment("default.yaml", scaled(robots, allocator, steps, overrides))
    plain, recorded_sim = Simulation(exp), Simulation(exp)
    for _ in range(min(50, steps)):
        plain.step()
        recorded_sim.step()
    block = max(exp.record.batch_steps, steps // 4, 1)
    plain_wall = recorded_wall = 0.0
    cpu = host_steal.read()
    with tempfile.TemporaryDirectory(prefix="aita-bench-") as tmp, StepRecorder(Path(tmp) / "bag", exp) as recorder:
        recorder.drain()  # the writer up and its bag open
        for done in range(0, steps, block):
            turn = min(block, steps - done)
            started = time.perf_counter()
            for _ in range(turn):
                plain.step()
            plain_wall += time.perf_counter() - started
            started = time.perf_counter()
            for _ in range(turn):
                recorded_sim.step(recorder)
            # The turn's writes count; closing the bag does not (a fixed ~0.2 s, its
            # metadata, whatever the run's length).
            recorder.drain()
            recorded_wall += time.perf_counter() - started
    recorded, unrecorded = steps / recorded_wall, steps / plain_wall
    row = {"engine": "inproc", "robots": robots, "allocator": allocator, "steps": steps, "recorded": True,
           "status_every": exp.record.status_every, "writer": exp.record.writer, "steps_per_s": round(recorded, 1),
           "unrecorded_steps_per_s": round(unrecorded, 1), "recorded_share": round(recorded / unrecorded, 3),
           "host_steal": host_steal.steal_share(cpu, host_steal.read())}
    return _with_overrides(row, overrides)


def bench_ros(args: Any) -> list[dict[str, Any]]:
    """``aita bench --engine ros``: steps per second of the node set, the recorder on."""
    import tempfile

    from aita_sim import run_folder
    from aita_tools.launcher import run_ros

    rows = []
    for robots, allocator in ros_cases(args):
        steps = args.steps or 1000
        exp = load_experiment("default.yaml", ["run.target_processed=null", *args.set],
                              allocator=allocator, robots=robots, steps=steps)
        speeds, startups, steals = [], [], []
        cpu = host_steal.read()
        for _ in range(args.repeat):
            run_cpu = host_steal.read()
            with tempfile.TemporaryDirectory(prefix="aita-bench-") as tmp:
                out = Path(tmp) / "run"
                run_folder.prepare(out, exp)
                timings: dict[str, float] = {}
                speeds.append(steps / run_ros(exp, out, progress=False, timings=timings))
                startups.append(timings.get("startup_s", float("nan")))
            steals.append(host_steal.steal_share(run_cpu, host_steal.read()))
        speed = statistics.median(speeds)
        row = {"engine": "ros", "robots": robots, "allocator": exp.run.allocator, "steps": steps,
               "steps_per_s": round(speed, 1), "robot_steps_per_s": round(speed * robots, 1),
               "startup_s": round(statistics.median(startups), 2), "startup_max_s": round(max(startups), 2),
               "runs_steps_per_s": [round(v, 1) for v in speeds],
               "runs_startup_s": [round(v, 2) for v in startups],
               "host_steal": host_steal.steal_share(cpu, host_steal.read()), "runs_host_steal": steals}
        row = _with_overrides(row, tuple(args.set))
        rows.append(row)
        print(json.dumps(row) if args.json else
              f"    ros {robots:>6} {row['allocator']:>9} {row['steps_per_s']:>10.1f} steps/s "
              f"{row['robot_steps_per_s']:>12.0f} robot-steps/s, first step after {row['startup_s']:.1f} s "
              f"(at most {row['startup_max_s']:.1f}), host steal {_percent(row['host_steal'])}",
              flush=True)
    return rows


def main(args: argparse.Namespace) -> int:
    """Run the cases, print JSON lines or a table, write bench.json."""
    if args.repeat < 1:
        raise UserError(f"--repeat: must be at least 1, got {args.repeat}")
    if args.engine == "ros":
        rows = bench_ros(args)
    else:
        cases = inproc_cases()
        if args.robots:
            wanted = set(_sizes(args.robots))
            cases = [c for c in cases if c[0] in wanted] or [(n, args.allocator or "rnd", ()) for n in sorted(wanted)]
        if args.allocator:
            cases = [c for c in cases if c[1] == args.allocator] or [(c[0], args.allocator, ()) for c in cases]
        overrides = tuple(args.set)
        if overrides:  # the user's variant instead of the cases' own
            cases = [(robots, allocator, ()) for robots, allocator, _ in cases]
        cases = list(dict.fromkeys(cases))  # one row per case, in order
        load_experiment("default.yaml", list(overrides))  # a bad override: one line, before any case
        rows = []
        for robots, allocator, own in cases:
            # About a second a case: a shorter one measures the host's hiccups more than the step.
            steps = args.steps or (10000 if robots <= 40 else 4000 if robots <= 100 else 400 if robots <= 1000 else 60)
            rows.append(measure_inproc(robots, allocator, steps, own + overrides, args.repeat))
            row = rows[-1]
            if args.json:
                print(json.dumps(row), flush=True)
            else:
                print(f"{row['engine']:>7} {row['robots']:>6} {row['allocator']:>9} "
                      f"{row['steps_per_s']:>10.1f} steps/s "
                      f"{row['robot_steps_per_s']:>12.0f} robot-steps/s "
                      f"{row['us_per_robot_step']:>7.2f} us/robot-step, host steal {_percent(row['host_steal'])}",
                      flush=True)
        if (40, "daita", ()) in cases:
            # What recording costs, on the README's main job (experiment 1, DAITA, 40 robots).
            row = measure_recorded(40, "daita", args.steps or 8000, overrides)
            rows.append(row)
            print(json.dumps(row) if args.json else
                  f"{'inproc':>7} {40:>6} {'daita':>9} {row['steps_per_s']:>10.1f} steps/s recorded "
                  f"({100 * row['recorded_share']:.0f} % of {row['unrecorded_steps_per_s']:.1f} unrecorded)",
                  flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench.json").write_text(json.dumps({"host": platform.node(), "python": platform.python_version(),
                                                "rows": rows}, indent=2))
    return 0
