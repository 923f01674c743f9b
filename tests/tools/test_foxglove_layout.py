"""The shipped Foxglove layout reads only what the live bridge and a replay serve."""
from __future__ import annotations

import json
import re
from pathlib import Path

from aita_allocators import graph

LAYOUT = Path(__file__).resolve().parents[2] / "docs" / "foxglove" / "aita-layout.json"


def test_the_layout_draws_the_markers_and_plots_demand_against_working_robots_per_task() -> None:
    layout = json.loads(LAYOUT.read_text())
    panels = layout["configById"]
    three_d = [c for k, c in panels.items() if k.startswith("3D!")]
    assert three_d and all(three_d[0]["topics"][topic]["visible"] for topic in (graph.MARKERS, graph.RESOURCES))
    paths = [p["value"] for k, c in panels.items() if k.startswith("Plot!") for p in c["paths"]]
    for task in range(3):
        assert f"{graph.DEMAND_SUPPLY}.demand[{task}]" in paths and f"{graph.DEMAND_SUPPLY}.supply[{task}]" in paths
    assert f"{graph.DEMAND_SUPPLY}.processed" in paths
    served = {graph.DEMAND_SUPPLY, graph.SNAPSHOT, graph.RADIO_STATS, graph.NEST_VIEW, graph.POSES, graph.MARKERS,
              graph.RESOURCES, graph.CLOCK}
    assert {re.match(r"(/[a-z_/]+)", p).group(1).rsplit(".", 1)[0] for p in paths} <= served
    placed = set(re.findall(r'"((?:3D|Plot)![a-z]+)"', json.dumps(layout["layout"])))
    assert placed == set(panels)  # every panel is on the screen, none missing
