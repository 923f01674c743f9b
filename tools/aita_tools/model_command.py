"""``aita model``: Cornejo's abstract model over colony sizes and seeds, as JSON and a figure."""
from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from aita_tools import config_files
from aita_tools.errors import UserError
from aita_tools.paths import config_path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``aita model``; each overrides the config's ``model`` or ``aita`` key."""
    parser.add_argument("--config", default="model.yaml", help="model config (default: configs/model.yaml)")
    parser.add_argument("--robots", help="colony sizes, comma separated (e.g. 50,100,1000,10000)")
    parser.add_argument("--demand", help="demand per task, comma separated (e.g. 10,20,15)")
    parser.add_argument("--seeds", type=int, help="runs per colony size")
    parser.add_argument("--rounds", type=int, help="rounds per run (default 500)")
    parser.add_argument("--rule", choices=["corrected", "paper_literal"], help="AITA potential rule")
    parser.add_argument("--noise", choices=["exact", "threshold", "sigmoid"], help="feedback kind")
    parser.add_argument("--lam", type=float, help="sigmoid steepness")
    parser.add_argument("--gamma", type=float, help="threshold-noise half-width")
    parser.add_argument("--confirmed", action="store_true", default=None,
                        help="act only on two agreeing feedback samples (noise-tolerant AITA)")
    parser.add_argument("--lack-at-zero", action="store_true", default=None, help="tie rule: q = 0 is a lack")
    parser.add_argument("--step-at", type=int, help="round at which the demand changes")
    parser.add_argument("--demand-after", help="demand after --step-at, comma separated")
    parser.add_argument("--remove-at", type=int, help="round at which workers are removed")
    parser.add_argument("--remove-fraction", type=float, help="fraction of the workers removed")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a config value")
    parser.add_argument("--json", action="store_true", help="print one JSON object per colony size")
    parser.add_argument("--out", default="runs/model", help="folder for results.json and model.png")
    parser.add_argument("--no-figure", action="store_true", help="skip the figure")


def _numbers(text: str, option: str, kind: type = float) -> list[Any]:
    try:
        values = [kind(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise UserError(f"{option}: expected comma-separated numbers, got {text!r}") from None
    if not values:
        raise UserError(f"{option}: expected at least one number")
    return values


def _config(args: argparse.Namespace) -> dict[str, Any]:
    data = config_files.apply_overrides(config_files.load(config_path(args.config)), args.set)
    model, aita = data.setdefault("model", {}), data.setdefault("aita", {})
    feedback = aita.setdefault("feedback", {})
    if args.robots:
        model["robots"] = _numbers(args.robots, "--robots", int)
    if args.demand:
        model["demand"] = _numbers(args.demand, "--demand")
    if args.demand_after:
        model["demand_after"] = _numbers(args.demand_after, "--demand-after")
    for option, key in (("seeds", "seeds"), ("rounds", "rounds"), ("step_at", "step_at"),
                        ("remove_at", "remove_at"), ("remove_fraction", "remove_fraction")):
        if getattr(args, option) is not None:
            model[key] = getattr(args, option)
    if args.rule:
        aita["potential_rule"] = args.rule
    if args.noise:
        feedback["kind"] = args.noise
    for option in ("lam", "gamma"):
        if getattr(args, option) is not None:
            feedback[option] = getattr(args, option)
    if args.lack_at_zero:
        feedback["lack_at_zero"] = True
    if args.confirmed:
        model["confirmed"] = True
    return data


def main(args: argparse.Namespace) -> int:
    """Run the model, print JSON rows or a table, write results and the figure."""
    from tqdm import tqdm

    from aita_allocators.core.aita import AitaParams
    from aita_allocators.core.typed_config import ConfigError, build
    from aita_allocators.model.abstract import ModelParams, run, summarise

    data = _config(args)
    try:
        model = build(ModelParams, data["model"], "model")
        aita = build(AitaParams, data["aita"], "aita")
    except ConfigError as error:
        raise UserError(f"config: {error}") from None
    rules = [aita.potential_rule]
    if not args.no_figure:
        rules.append("paper_literal" if aita.potential_rule == "corrected" else "corrected")
    jobs = [(rule, n, model.first_seed + s) for rule in rules for n in model.robots for s in range(model.seeds)]
    results: dict[str, dict[int, list[Any]]] = {rule: {n: [] for n in model.robots} for rule in rules}
    walls: dict[tuple[str, int], float] = {}
    for rule, n, seed in tqdm(jobs, desc="aita model", unit="run", disable=None, file=sys.stderr):
        started = time.perf_counter()
        results[rule][n].append(run(model, replace(aita, potential_rule=rule), n, seed))
        walls[(rule, n)] = walls.get((rule, n), 0.0) + time.perf_counter() - started
    disturbed = bool(model.events())
    rows = []
    for rule in rules:
        for n in model.robots:
            row = {"rule": rule, **summarise(results[rule][n], disturbed), "rounds_limit": model.rounds,
                   "feedback": aita.feedback.kind, "wall_s": round(walls[(rule, n)], 3)}
            rows.append(row)
    requested = [r for r in rows if r["rule"] == aita.potential_rule]
    if args.json:
        for row in requested:
            print(json.dumps(row))
    else:
        print(f"{'robots':>8} {'rounds (median)':>16} {'converged':>10} {'steady cost':>12} {'switches/robot':>15}")
        for row in requested:
            median = "-" if row["rounds_median"] is None else f"{row['rounds_median']:.1f}"
            cost = "-" if row["steady_cost"] is None else f"{row['steady_cost']:.2f}"
            print(f"{row['robots']:>8} {median:>16} {row['converged_runs']:>6}/{model.seeds:<3} {cost:>12} "
                  f"{row['switches_per_robot']:>15.2f}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps({"model": data["model"], "aita": data["aita"], "rows": rows},
                                                 indent=2, default=str))
    if not args.no_figure:
        from aita_tools.figures.model import plot_model

        figure = plot_model(results, model, aita.potential_rule, out / "model.png")
        print(f"figure: {figure}", file=sys.stderr)
    return 0
