"""``aita sweep CONFIG``: run an experiment grid on Dask distributed, resumably.

Every point runs in its own folder ``OUT/runs/<point>/`` (a normal run folder); a point whose
folder already holds a ``summary.json`` is skipped, so a rerun resumes. By default the runs go
to a local Dask cluster of worker processes on this machine (loopback only), which write into
the sweep folder directly; ``--scheduler tcp://HOST:PORT`` sends them to an existing cluster,
whose workers share no storage with the client: each runs its point in a folder of its own and
returns it through Dask as one compressed archive (summary, config, metrics and, unless
``--no-bags``, the bag), which the client unpacks into the sweep folder. A point whose worker is
lost is run again elsewhere (``--retries``). One failed run does not stop the others: it is
reported in the results table. At the end ``OUT/results.csv`` and ``results.json`` hold one row
per run.
"""
from __future__ import annotations

import argparse
import csv
import json
import shutil
import sys
import time
import traceback
from pathlib import Path
from typing import Any

import yaml

from aita_tools import config_files
from aita_tools.errors import UserError
from aita_tools.paths import config_path

# A sweep's runs write their bags in their own process: the workers fill the cores, and a
# writer process beside each run competes with the other runs (15 runs of 30,000 steps, two
# workers: 61-99 s with writer processes against 47-80 inline). ``--set`` may still choose one.
SWEEP_WRITER = "record.writer=inline"

COLUMNS = ["name", "label", "allocator", "robots", "seed", "status", "completion_step", "processed",
           "mean_squared_error", "mean_squared_error_10", "total_distance_m", "task_switches_mean",
           "activity_changes_mean", "perception_error_mean", "steps",
           "wall_s", "error"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``aita sweep``."""
    parser.add_argument("--engine", choices=["inproc", "ros"], default="inproc", help="engine of every run")
    parser.add_argument("--out", help="sweep folder (default: runs/sweep-<config name>)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a config value")
    parser.add_argument("--workers", type=int, default=2, help="local cluster: worker processes")
    parser.add_argument("--scheduler", help="address of an existing Dask scheduler, e.g. tcp://10.0.0.5:8786")
    parser.add_argument("--only", help="run only points whose name contains this text "
                                       "(or any of several, comma separated)")
    parser.add_argument("--dry-run", action="store_true", help="list the points and exit")
    parser.add_argument("--report", action="store_true", help="write the figures and report.md at the end")
    parser.add_argument("--no-bags", action="store_true",
                        help="existing cluster: bring back each run's summary, config and metrics, not its bag")
    parser.add_argument("--retries", type=int, default=2,
                        help="times a point is run again when its worker is lost (default 2)")


def run_point(config: dict[str, Any], folder: str, engine: str) -> dict[str, Any]:
    """Run one point into its folder (on a Dask worker); returns its summary."""
    import os

    from aita_sim import run_folder
    from aita_sim.config import experiment_from_mapping

    out = Path(folder)
    done = out / run_folder.SUMMARY
    if done.is_file():
        return json.loads(done.read_text())
    if (out / run_folder.BAG).exists():
        shutil.rmtree(out / run_folder.BAG)  # an interrupted run: start it again
    exp = experiment_from_mapping(config)
    bag = run_folder.prepare(out, exp)
    if engine == "ros":
        from aita_tools.launcher import run_ros

        os.environ.pop("ROS_DOMAIN_ID", None)  # each run claims its own domain
        wall = run_ros(exp, out, progress=False)
    else:
        from aita_sim.engine import inproc

        wall = inproc.run(exp, bag, progress=False).wall_s
    from aita_sim.analysis.metrics import write_metrics
    from aita_sim.analysis.summary import read_series

    series = read_series(bag)  # read once, for the summary and the series the figures need
    summary = run_folder.write_summary(out, exp, engine, wall, series=series)
    write_metrics(series, exp.run.target_processed, out / "metrics")
    return summary


def run_point_shipped(config: dict[str, Any], name: str, engine: str, with_bag: bool) -> tuple[dict[str, Any], bytes]:
    """Run one point in a folder of the worker's own and return its summary and the folder as a
    gzipped tar (without the bag unless ``with_bag``): the worker's disk is not the client's."""
    import tempfile

    with tempfile.TemporaryDirectory(prefix="aita-point-") as scratch:
        folder = Path(scratch) / name
        summary = run_point(config, str(folder), engine)
        return summary, pack_run(folder, with_bag)


def pack_run(folder: Path, with_bag: bool) -> bytes:
    """A run folder as a gzipped tar whose members are relative to it (logs and keys left out)."""
    import io
    import tarfile

    skipped = {"logs", "run.key", "rejected"} | (set() if with_bag else {"bag"})
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w:gz") as archive:
        for path in sorted(folder.iterdir()):
            if path.name not in skipped:
                archive.add(path, arcname=path.name)
    return buffer.getvalue()


def unpack_run(blob: bytes, folder: Path) -> None:
    """Unpack a shipped run into ``folder`` (replacing what an interrupted attempt left)."""
    import io
    import tarfile

    if folder.exists():
        shutil.rmtree(folder)
    folder.mkdir(parents=True)
    with tarfile.open(fileobj=io.BytesIO(blob), mode="r:gz") as archive:
        archive.extractall(folder, filter="data")  # members stay inside the folder


def _row(point: Any, summary: dict[str, Any] | None) -> dict[str, Any]:
    """A point's row of the results table (from its summary, when it ran)."""
    row: dict[str, Any] = {"name": point.name, "label": point.label(), "allocator": point.allocator,
                           "robots": point.robots, "seed": point.seed}
    row.update({k: v for k, v in point.settings})
    if summary is not None:
        row.update({k: summary.get(k) for k in COLUMNS if k in summary})
        row["messages_sent"] = summary.get("messages", {}).get("sent")
        row["status"] = "ok"
    return row


def _client(args: argparse.Namespace) -> Any:
    from dask.distributed import Client, LocalCluster

    if args.scheduler:
        return Client(args.scheduler), None
    cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None, silence_logs=40)
    return Client(cluster), cluster


def main(args: argparse.Namespace) -> int:
    """Expand, validate, run, tabulate."""
    from tqdm import tqdm

    from aita_allocators.core.typed_config import ConfigError
    from aita_sim.sweep import expand, point_config, validate

    path = config_path(args.config)
    base = config_files.apply_overrides(config_files.load(path), [SWEEP_WRITER, *args.set])
    try:
        points = expand(base)
        if args.only:
            wanted = [w for w in args.only.split(",") if w]
            points = [p for p in points if any(w in p.name for w in wanted)]
        validate(base, points)
    except ConfigError as error:
        raise UserError(f"config: {error}") from None
    out = Path(args.out or f"runs/sweep-{Path(path).stem}")
    if args.dry_run:
        print("\n".join(p.name for p in points))
        return 0
    (out / "runs").mkdir(parents=True, exist_ok=True)
    (out / "sweep.yaml").write_text(yaml.safe_dump(dict(base), sort_keys=False))
    started = time.perf_counter()
    client, cluster = _client(args)
    shipped = cluster is None  # an existing cluster's workers do not share the client's disk
    if shipped and getattr(client, "dashboard_link", None):
        print(f"aita sweep: Dask dashboard at {client.dashboard_link}", file=sys.stderr)
    rows: dict[str, dict[str, Any]] = {}
    try:
        done = {p.name: json.loads((out / "runs" / p.name / "summary.json").read_text()) for p in points
                if (out / "runs" / p.name / "summary.json").is_file()}  # a rerun resumes
        if shipped:
            futures = {client.submit(run_point_shipped, point_config(base, p), p.name, args.engine, not args.no_bags,
                                     key=f"aita-{out.name}-{p.name}", pure=False, retries=args.retries): p
                       for p in points if p.name not in done}
        else:
            futures = {client.submit(run_point, point_config(base, p), str(out / "runs" / p.name), args.engine,
                                     key=f"aita-{out.name}-{p.name}", pure=False, retries=args.retries): p
                       for p in points if p.name not in done}
        from dask.distributed import as_completed

        for future in tqdm(as_completed(futures), total=len(futures), desc="aita sweep", unit="run",
                           file=sys.stderr):
            point = futures[future]
            try:
                summary = future.result()
                if shipped:
                    summary, blob = summary
                    unpack_run(blob, out / "runs" / point.name)
                row = _row(point, summary)
            except Exception as error:  # noqa: BLE001 - one failed run must not stop the sweep
                row = _row(point, None)
                row["status"] = "failed"
                row["error"] = f"{type(error).__name__}: {error}".replace("\n", " ")[:500]
                print(f"aita sweep: {point.name} failed: {row['error']}", file=sys.stderr)
                traceback.clear_frames(error.__traceback__)
            rows[point.name] = row
        for point in points:
            if point.name in done:
                rows[point.name] = _row(point, done[point.name])
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    ordered = [rows[p.name] for p in points]
    extra = sorted({k for r in ordered for k in r} - set(COLUMNS))
    with (out / "results.csv").open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS + extra)
        writer.writeheader()
        writer.writerows(ordered)
    (out / "results.json").write_text(json.dumps(ordered, indent=2))
    failed = [r for r in ordered if r["status"] != "ok"]
    if args.report:
        from aita_tools.report_command import write_report

        print(f"report: {write_report(out)}")
    print(f"{len(ordered) - len(failed)} runs ok, {len(failed)} failed, {time.perf_counter() - started:.1f} s; "
          f"results: {out / 'results.csv'}")
    return 1 if failed else 0
