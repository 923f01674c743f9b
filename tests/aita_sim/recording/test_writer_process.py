"""The bag writer in a process of its own: the same bytes as writing inline, a failure of
its own as one clear error, and a readable bag when the run's process dies."""
from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from aita_allocators.graph import NEST_VIEW
from aita_sim import run_folder
from aita_sim.engine import inproc
from aita_sim.engine.inproc import Simulation
from aita_sim.engine.step_recorder import StepRecorder
from aita_sim.recording.writer_process import RecordingError

BASE = ["run.robots=12", "run.max_steps=260", "run.target_processed=null", "record.batch_steps=25",
        "record.snapshot_every=40"]


def _mcap(folder: Path) -> bytes:
    (file,) = folder.glob("*.mcap")
    return file.read_bytes()


def test_the_writer_process_writes_the_bytes_of_the_inline_writer(tmp_path, experiment) -> None:
    bags = {}
    for writer in ("process", "inline"):
        exp = experiment(*BASE, f"record.writer={writer}", allocator="caita")  # the nest's view too
        bags[writer] = run_folder.prepare(tmp_path / writer, exp)
        inproc.run(exp, bags[writer], progress=False)
    assert _mcap(bags["process"]) == _mcap(bags["inline"])
    with AnyReader([bags["process"]]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts["/clock"] == 261 and counts["/world/snapshot"] == 8 and counts[NEST_VIEW] == 26


def test_a_writer_that_cannot_write_its_bag_is_one_clear_error(tmp_path, experiment) -> None:
    exp = experiment(*BASE, "record.writer=process")
    taken = tmp_path / "bag"
    taken.mkdir()  # rosbags refuses to write into an existing folder
    sim = Simulation(exp)
    with pytest.raises(RecordingError, match=r"^the bag writer (ended early|stopped reading): .*exists"):
        with StepRecorder(taken, exp) as recorder:
            for _ in range(60):
                sim.step(recorder)
            recorder.drain()


_KILLED_RUN = textwrap.dedent("""
    import os, signal, sys
    from pathlib import Path
    from aita_tools.config_files import load_experiment
    from aita_sim.engine.inproc import Simulation
    from aita_sim.engine.step_recorder import StepRecorder

    exp = load_experiment("default.yaml", sys.argv[2:])
    sim = Simulation(exp)
    recorder = StepRecorder(Path(sys.argv[1]), exp).__enter__()
    for _ in range(95):
        sim.step(recorder)
    recorder.drain()
    print(recorder.writer_pid, flush=True)
    os.kill(os.getpid(), signal.SIGKILL)
""")


def test_the_bag_of_a_killed_run_is_closed_and_holds_what_was_written(tmp_path) -> None:
    bag = tmp_path / "bag"
    run = subprocess.run([sys.executable, "-c", _KILLED_RUN, str(bag), *BASE, "record.writer=process"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == -9, run.stderr
    writer = int(run.stdout.split()[-1])
    deadline = time.monotonic() + 30
    while _alive(writer):  # the writer reads the end of its input, closes the bag and exits
        assert time.monotonic() < deadline, "the writer did not end"
        time.sleep(0.05)
    with AnyReader([bag]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts["/clock"] == 95 and counts["/world/snapshot"] == 3  # steps 0 .. 94; 0, 40, 80


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    with open(f"/proc/{pid}/stat") as stat:  # a zombie has ended
        return stat.read().split(") ")[-1][0] != "Z"
