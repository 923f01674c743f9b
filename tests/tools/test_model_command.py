"""`aita model`: the documented command lines, their JSON, and the figure."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path


def aita_model(*args: str, out: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "aita_tools.cli", "model", *args, "--out", str(out)],
                          capture_output=True, text=True, timeout=300)


def rows(result: subprocess.CompletedProcess[str]) -> list[dict]:
    assert result.returncode == 0, result.stderr
    return [json.loads(line) for line in result.stdout.splitlines()]


def test_json_rows_per_colony_size_and_a_figure(tmp_path: Path) -> None:
    out = rows(aita_model("--robots", "50,500", "--demand", "10,20,15", "--seeds", "3", "--json", out=tmp_path))
    assert [r["robots"] for r in out] == [50, 500]
    for r in out:
        assert r["rounds_median"] is not None and r["steady_cost"] is not None
        assert r["rule"] == "corrected"
    figure = tmp_path / "model.png"
    assert figure.stat().st_size > 10_000
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    saved = json.loads((tmp_path / "results.json").read_text())
    assert {r["rule"] for r in saved["rows"]} == {"corrected", "paper_literal"}


def test_the_printed_rule_reports_null(tmp_path: Path) -> None:
    out = rows(aita_model("--robots", "200", "--seeds", "3", "--rule", "paper_literal", "--rounds", "200",
                          "--json", "--no-figure", out=tmp_path))
    assert out[0]["rounds_median"] is None and out[0]["rule"] == "paper_literal"


def test_noise_and_a_demand_step(tmp_path: Path) -> None:
    out = rows(aita_model("--robots", "300", "--seeds", "2", "--noise", "sigmoid", "--lam", "2.0",
                          "--step-at", "150", "--demand-after", "20,5,15", "--rounds", "300", "--json",
                          "--no-figure", out=tmp_path))
    assert out[0]["feedback"] == "sigmoid"
    assert "reconverge_median" in out[0]


def test_bad_values_are_one_line_errors(tmp_path: Path) -> None:
    for args in (["--robots", "lots"], ["--demand", "1,2"], ["--set", "model.rounds=-3"],
                 ["--set", "model.nope=1"], ["--step-at", "10"]):
        result = aita_model(*args, "--no-figure", out=tmp_path)
        assert result.returncode == 2, (args, result.stderr)
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and "error" in lines[0] and "Traceback" not in result.stderr, result.stderr
