"""The node processes' memory record: sampled from /proc, growth fitted per process."""
from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

from aita_tools import resident_memory as memory


def test_the_sampler_records_a_growing_child_and_the_fit_sees_it(tmp_path: Path) -> None:
    # The grower says when it has grown: the sampler runs until then, however slow the host.
    grower = subprocess.Popen([sys.executable, "-c",
                               "import time\nblocks = []\nfor _ in range(12):\n"
                               "    blocks.append(bytearray(8 * 2**20)); time.sleep(0.1)\n"
                               "print('grown', flush=True)\ntime.sleep(60)"], stdout=subprocess.PIPE, text=True)
    steady = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    started = time.monotonic()
    path = tmp_path / "memory.csv"
    sampler = memory.ResidentMemorySampler({"grower": grower, "steady": steady}, path, 0.05,
                                   step=lambda: int(100 * (time.monotonic() - started))).start()
    assert grower.stdout is not None and grower.stdout.readline().strip() == "grown"
    sampler.stop()
    for child in (grower, steady):
        child.kill()
        child.wait()
    rows = memory.read(path)
    assert {r["process"] for r in rows} == {"grower", "steady"}
    fit = memory.growth(rows, warmup_fraction=0.0)
    assert fit["grower"]["peak_mib"] - fit["steady"]["peak_mib"] > 60
    assert fit["grower"]["mib_per_1000_steps"] > 10 * max(fit["steady"]["mib_per_1000_steps"], 1.0)


def test_a_gone_process_reads_as_none() -> None:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    assert memory.rss_mib(child.pid) is None
