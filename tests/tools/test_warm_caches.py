"""After the kernels are compiled ahead (what setup does), a run compiles nothing: no numba
cache file is written by a node set or an in-process run of the same allocator."""
from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def aita(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "aita_tools.cli", *args], capture_output=True, text=True, timeout=300)


def _cache_files() -> dict[Path, float]:
    return {path: path.stat().st_mtime for package in ("aita_allocators", "aita_sim")
            for pattern in ("*.nbi", "*.nbc") for path in (ROOT / package).rglob(f"__pycache__/{pattern}")}


def test_after_compiling_ahead_a_run_compiles_nothing(tmp_path: Path) -> None:
    warmed = subprocess.run([sys.executable, "-m", "aita_tools.warm_caches", "--allocator", "psi"],
                            capture_output=True, text=True, timeout=600)
    assert warmed.returncode == 0, warmed.stderr[-2000:]
    assert "[setup] compiled psi (1/1)" in warmed.stderr and "ROS domain" not in warmed.stderr
    before, mark = _cache_files(), time.time()
    assert before  # the caches are there
    for engine in ("ros", "inproc"):
        run = aita("run", "--engine", engine, "--allocator", "psi", "--robots", "12", "--steps", "40", "--quiet",
                   "--no-figures", "--out", str(tmp_path / engine))
        assert run.returncode == 0, run.stderr[-2000:]
    after = _cache_files()
    written = sorted(str(path.relative_to(ROOT)) for path, stamp in after.items()
                     if path not in before or stamp > before[path] or stamp > mark)
    assert written == []
