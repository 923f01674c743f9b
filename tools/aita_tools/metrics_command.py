"""``aita metrics RUN|BAG``: recompute every metric of a recorded run from its bag."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import yaml

from aita_tools.errors import UserError


def main(args: argparse.Namespace) -> int:
    """Write the metric files and print the summary."""
    from aita_sim.analysis.metrics import metrics_from_bag
    from aita_sim.analysis.summary import BagError

    target_path = Path(args.bag)
    bag = target_path / "bag" if (target_path / "bag" / "metadata.yaml").is_file() else target_path
    run = bag.parent
    target = args.target
    if target is None and (run / "config.yaml").is_file():
        target = yaml.safe_load((run / "config.yaml").read_text()).get("run", {}).get("target_processed")
    out = Path(args.out) if args.out else run / "metrics"
    try:
        summary = metrics_from_bag(bag, out, target)
    except BagError as error:
        raise UserError(str(error)) from None
    summary.update(_identity(run))
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    # stdout is the JSON alone (for jq and scripts); where the files went is for the reader.
    print(json.dumps(summary, indent=2))
    print(f"metrics: {out}", file=sys.stderr)
    return 0


_IDENTITY = ("wall_s", "robots", "allocator", "seed", "engine", "rejected", "interrupted")


def _identity(run: Path) -> dict[str, object]:
    """What the bag does not say about its run: from the run's own summary.json, else from its
    config (the engine and wall time are then unknown)."""
    own = run / "summary.json"
    if own.is_file():
        data = json.loads(own.read_text())
        return {k: data[k] for k in _IDENTITY if k in data}
    config = run / "config.yaml"
    if config.is_file():
        section = (yaml.safe_load(config.read_text()) or {}).get("run", {})
        return {"robots": section.get("robots"), "allocator": section.get("allocator"), "seed": section.get("seed")}
    return {}
