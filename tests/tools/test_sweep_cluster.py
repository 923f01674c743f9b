"""`aita sweep --scheduler`: a real Dask scheduler and two workers that share no storage with
the client (each worker in a mount namespace of its own, a private tmpfs over the client's
folder); every point's artifacts come back to the client, `aita report` works there, a rerun
resumes, `--no-bags` leaves the bags behind."""
from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow



def _namespaces_available() -> str | None:
    if os.geteuid() != 0:
        return "needs root for mount namespaces (unshare -m)"
    if shutil.which("unshare") is None:
        return "needs unshare (util-linux)"
    if subprocess.run(["unshare", "-m", "true"], capture_output=True).returncode != 0:
        return "this host does not allow mount namespaces"
    return None


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def wait_for_workers(address: str, count: int, timeout_s: float = 60) -> None:
    from dask.distributed import Client

    with Client(address, timeout=timeout_s) as client:
        client.wait_for_workers(count, timeout=timeout_s)


def sweep(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "aita_tools.cli", "sweep", *args], capture_output=True, text=True,
                          timeout=600)


@pytest.fixture
def cluster(tmp_path: Path):
    """A scheduler on loopback and two workers that cannot see ``tmp_path`` (the client's)."""
    why = _namespaces_available()
    if why:
        pytest.skip(why)
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = str(Path(sys.executable).with_name("dask"))
    processes = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                   "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    # Each worker: its own mount namespace with an empty tmpfs where the client's folder is.
    hide = f"mount -t tmpfs tmpfs {tmp_path} && exec {dask} worker {address} --nthreads 1 --no-dashboard"
    for _ in range(2):
        processes.append(subprocess.Popen(["unshare", "-m", "--propagation", "private", "sh", "-c", hide],
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    try:
        wait_for_workers(address, 2)
        yield address
    finally:
        for process in reversed(processes):
            process.terminate()
        for process in processes:
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


def test_a_sweep_on_a_cluster_without_shared_storage_comes_back_whole(tmp_path: Path, cluster: str,
                                                                      tiny_sweep) -> None:
    config = tiny_sweep()
    out = tmp_path / "sweep"
    first = sweep(str(config), "--out", str(out), "--scheduler", cluster)
    assert first.returncode == 0, first.stderr[-3000:]
    runs = sorted((out / "runs").iterdir())
    assert len(runs) == 4
    for run in runs:
        summary = json.loads((run / "summary.json").read_text())
        assert summary["steps"] == 120 and summary["engine"] == "inproc"
        assert (run / "metrics" / "timeseries.csv").is_file() and (run / "bag" / "metadata.yaml").is_file()
        assert (run / "config.yaml").is_file()
    stamp = (runs[0] / "summary.json").stat().st_mtime_ns
    again = sweep(str(config), "--out", str(out), "--scheduler", cluster)
    assert again.returncode == 0, again.stderr[-3000:]
    assert (runs[0] / "summary.json").stat().st_mtime_ns == stamp  # a rerun resumes: nothing redone
    assert len(json.loads((out / "results.json").read_text())) == 4
    report = subprocess.run([sys.executable, "-m", "aita_tools.cli", "report", str(out)], capture_output=True,
                            text=True, timeout=300)
    assert report.returncode == 0, report.stderr[-2000:]
    assert "| daita x5 | 2 |" in (out / "report.md").read_text()
    plot = subprocess.run([sys.executable, "-m", "aita_tools.cli", "plot", str(runs[0])], capture_output=True,
                          text=True, timeout=300)
    assert plot.returncode == 0, plot.stderr[-2000:]

    light = tmp_path / "light"
    result = sweep(str(config), "--out", str(light), "--scheduler", cluster, "--no-bags", "--only", "rnd")
    assert result.returncode == 0, result.stderr[-3000:]
    kept = sorted((light / "runs").iterdir())
    assert len(kept) == 2 and all((r / "summary.json").is_file() and not (r / "bag").exists() for r in kept)
    assert all((r / "metrics" / "labour.csv").is_file() for r in kept)
