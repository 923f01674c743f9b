"""`aita sweep`: grids, validation, Dask local cluster, one failing run, resume."""
from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from aita_allocators.core.typed_config import ConfigError
from aita_sim.sweep import expand
from aita_tools import config_files
from aita_tools.paths import CONFIG_DIR


def sweep(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "aita_tools.cli", "sweep", *args], capture_output=True, text=True,
                          timeout=600)


def test_grids_expand_per_group_and_seed() -> None:
    base = config_files.load(CONFIG_DIR / "exp1.yaml")
    points = expand(base)
    assert len(points) == (2 * 7 + 6 - 2) * 5  # caita/daita x 7 counts, all six at 40 (two already there)
    assert len({p.name for p in points}) == len(points)
    noise = expand(config_files.load(CONFIG_DIR / "noise.yaml"))
    assert {dict(p.settings)["radio.p_noise"] for p in noise} == {0.0, 0.3, 0.7, 0.99}


@pytest.mark.parametrize("sweep_section, key", [
    ({"seeds": [], "groups": [{}]}, "sweep.seeds"),
    ({"seeds": [0], "groups": [{"robots": 40}]}, "sweep.groups[0].robots"),
    ({"seeds": [0], "groups": [{}], "repeat": 2}, "sweep.repeat"),
])
def test_bad_grids_name_the_key(sweep_section, key) -> None:
    base = config_files.load(CONFIG_DIR / "default.yaml")
    with pytest.raises(ConfigError) as error:
        expand({**base, "sweep": sweep_section})
    assert error.value.key == key


@pytest.mark.slow
def test_a_sweep_runs_on_a_local_dask_cluster_reports_a_failure_and_resumes(tmp_path: Path, tiny_sweep) -> None:
    config = tiny_sweep("    - {allocators: [rnd], robots: [300], arena.scale: [0.05]}\n")
    out = tmp_path / "sweep"
    first = sweep(str(config), "--out", str(out), "--workers", "2")
    assert first.returncode == 1, first.stderr[-2000:]  # 300 robots do not fit a 0.5 m arena
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert len(rows) == 6
    ok = [r for r in rows if r["status"] == "ok"]
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(ok) == 4 and len(failed) == 2
    assert all("could not place the robots" in r["error"] for r in failed)
    assert {r["allocator"] for r in ok} == {"daita", "rnd"} and all(r["steps"] == "120" for r in ok)
    # The workers fill the cores: each run writes its own bag, without a writer process.
    run_config = yaml.safe_load((out / "runs" / ok[0]["name"] / "config.yaml").read_text())
    assert run_config["record"]["writer"] == "inline"
    done = out / "runs" / ok[0]["name"] / "summary.json"
    stamp = done.stat().st_mtime_ns
    again = sweep(str(config), "--out", str(out), "--workers", "2", "--only=-r5-")
    assert again.returncode == 0, again.stderr[-2000:]
    assert done.stat().st_mtime_ns == stamp  # finished runs are skipped, not redone
    rows = json.loads((out / "results.json").read_text())
    assert len(rows) == 4 and all(r["status"] == "ok" for r in rows)

    report = subprocess.run([sys.executable, "-m", "aita_tools.cli", "report", str(out)], capture_output=True,
                            text=True, timeout=300)
    assert report.returncode == 0, report.stderr[-2000:]
    text = (out / "report.md").read_text()
    assert "| daita x5 | 2 |" in text and "| rnd x5 | 2 |" in text and "## Ranking" in text
    for name in ("completion", "labour", "demand_vs_workers", "squared_error", "switches", "distance"):
        figure = out / "figures" / f"{name}.png"
        assert figure.stat().st_size > 10_000, name
        assert f"figures/{name}.png" in text


def test_two_sweeps_are_drawn_side_by_side_with_each_mechanism_alone(tmp_path: Path, tiny_sweep) -> None:
    from aita_tools.figures.models import experiment_of

    config = tiny_sweep("    - {allocators: [rnd], robots: [5], robot.search: [random_walk]}\n")
    sweeps = []
    for name in ("sweep-default", "sweep-profile"):
        result = sweep(str(config), "--out", str(tmp_path / name), "--workers", "1")
        assert result.returncode == 0, result.stderr[-2000:]
        sweeps.append(tmp_path / name)
    drawn = subprocess.run([sys.executable, "-m", "aita_tools.cli", "plot", *map(str, sweeps)], capture_output=True,
                           text=True, timeout=300)
    assert drawn.returncode == 0, drawn.stderr
    models = sweeps[0] / "figures" / "models.png"
    assert str(models) in drawn.stdout and models.stat().st_size > 20_000
    assert (sweeps[0] / "figures" / "ablation.png").stat().st_size > 15_000
    assert experiment_of({"label": "rnd x5"}) == "exp1"
    assert experiment_of({"label": "rnd x5 robot.search=random_walk"}) == "robot.search=random_walk"
    assert experiment_of({"label": "rnd x40 run.target_processed=None,run.max_steps=30000"}) == "exp2"
