"""Metrics from a synthetic bag with known answers, and from a real run (= its summary)."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import serialize_message

from aita_allocators import graph
from aita_msgs.msg import RadioStats, RobotStatus, WorldSnapshot
from aita_sim.analysis.metrics import metrics_from_bag
from aita_sim.analysis.summary import BagError, summary_from_bag
from aita_sim.recording import messages
from aita_sim.recording.bag import BagWriter


def synthetic_bag(path: Path) -> Path:
    """Three steps, two robots, numbers chosen so every metric is easy by hand."""
    topics = graph.recorded_topics(2, uses_nest=False)
    with BagWriter(path, topics) as bag:
        demand = [[10.0, 0.0, 0.0], [9.0, 1.0, 0.0], [8.0, 1.0, 1.0]]
        supply = [[0, 0, 0], [1, 1, 0], [2, 0, 1]]
        processed = [0, 0, 2]
        for step in range(3):
            bag.write(graph.DEMAND_SUPPLY, step, serialize_message(
                messages.demand_supply(step, 0.1, demand[step], supply[step], processed[step])))
            bag.write(graph.RADIO_STATS, step, serialize_message(
                RadioStats(step=step, sent=2, lost=1, out_of_range=0, dropped_capacity=0, delivered=1)))
        for robot, belief, task, state in ((0, [9.0, 1.0, 0.0], 0, 4), (1, [7.0, 1.0, 0.0], -1, 0)):
            status = RobotStatus(step=1, robot_id=robot, task=task, state=state)
            status.demand_belief = belief
            bag.write(graph.status_topic(robot), 1, serialize_message(status))
        snap = WorldSnapshot(step=2)
        snap.robot_distance = np.array([1.5, 2.5], np.float32)
        snap.robot_activity_changes = np.array([1, 3], np.uint32)
        snap.robot_task_changes = np.array([0, 1], np.uint32)
        bag.write(graph.SNAPSHOT, 2, serialize_message(snap))
    return path


def test_metrics_of_a_synthetic_bag(tmp_path: Path) -> None:
    bag = synthetic_bag(tmp_path / "bag")
    summary = metrics_from_bag(bag, tmp_path / "m", target=2)
    # squared error per step: 100; 64 + 0 + 0 = 64; 36 + 1 + 0 = 37
    assert summary["mean_squared_error"] == pytest.approx((100 + 64 + 37) / 3)
    assert summary["completion_step"] == 2 and summary["processed"] == 2 and summary["steps"] == 2
    assert summary["total_distance_m"] == pytest.approx(4.0) and summary["activity_changes_mean"] == 2.0
    assert summary["task_switches_mean"] == 0.5
    # Every 10th step: only step 0 here.
    assert summary["mean_squared_error_10"] == pytest.approx(100.0)
    robots = list(csv.DictReader((tmp_path / "m" / "robots.csv").open()))
    assert [(r["task_switches"], r["activity_changes"]) for r in robots] == [("0", "1"), ("1", "3")]
    # beliefs at step 1 against the truth [9, 1, 0]: robot 0 exact, robot 1 off by 2
    assert summary["perception_error_mean"] == pytest.approx(1.0)
    assert summary["messages"] == {"sent": 6, "lost": 3, "out_of_range": 0, "dropped_capacity": 0, "delivered": 3}
    labour = list(csv.DictReader((tmp_path / "m" / "labour.csv").open()))
    assert labour == [{"step": "1", "idle": "1", "task_foraging": "1", "task_nest_processing": "0",
                       "task_cleaning": "0", "state_resting": "1", "state_first_reserve": "0",
                       "state_second_reserve": "0", "state_temp_worker": "0", "state_core_worker": "1",
                       "perception_error": "1.0"}]
    rows = list(csv.DictReader((tmp_path / "m" / "timeseries.csv").open()))
    assert [r["squared_error"] for r in rows] == ["100.0", "64.0", "37.0"]
    assert json.loads((tmp_path / "m" / "summary.json").read_text()) == summary


def test_the_series_read_as_columns_are_those_decoded_message_by_message(tmp_path: Path, experiment,
                                                                        monkeypatch) -> None:
    """A run's bag (CAITA: the nest's view too) and the synthetic one (rclpy's bytes): the
    series the summary reads, by columns and, where columns cannot be read, one message at
    a time, are the same arrays."""
    from aita_sim import run_folder
    from aita_sim.analysis import summary
    from aita_sim.engine import inproc
    from aita_sim.recording.cdr_columns import ColumnReader

    exp = experiment("run.robots=10", "run.max_steps=300", "run.target_processed=null", "record.status_every=7",
                     allocator="caita")
    bags = [run_folder.prepare(tmp_path / "run", exp), synthetic_bag(tmp_path / "synthetic")]
    inproc.run(exp, bags[0], progress=False)
    by_columns = [summary.read_series(bag) for bag in bags]

    def refuse(self: ColumnReader, messages: list[bytes]) -> None:
        raise ValueError("read them one at a time")

    monkeypatch.setattr(ColumnReader, "read", refuse)
    one_by_one = [summary.read_series(bag) for bag in bags]
    for a, b in zip(by_columns, one_by_one):
        assert a.radio == b.radio and a.status_steps.size > 0
        for name in ("steps", "demand", "supply", "processed", "status_steps", "belief_error", "nest_error",
                     "labour_task", "labour_state", "radio_steps"):
            x, y = getattr(a, name), getattr(b, name)
            assert x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y, equal_nan=True), name
    assert by_columns[0].nest_error.size > 0


def test_metrics_of_a_real_run_equal_its_summary(tmp_path: Path, experiment) -> None:
    from aita_sim import run_folder
    from aita_sim.engine import inproc

    exp = experiment("run.robots=10", "run.max_steps=300", "run.target_processed=null", allocator="psi")
    bag = run_folder.prepare(tmp_path, exp)
    result = inproc.run(exp, bag, progress=False)
    summary = run_folder.write_summary(tmp_path, exp, "inproc", result.wall_s)
    again = metrics_from_bag(bag, tmp_path / "metrics", None)
    assert {k: summary[k] for k in again} == again


@pytest.mark.parametrize("content", [None, b"not a bag at all", b"\x89MCAP0\r\n" + b"\x00" * 40])
def test_broken_bags_give_a_clear_error(tmp_path: Path, content) -> None:
    folder = tmp_path / "bag"
    folder.mkdir()
    if content is not None:
        (folder / "metadata.yaml").write_text("rosbag2_bagfile_information: {version: 9}\n")
        (folder / "bag.mcap").write_bytes(content)
    with pytest.raises(BagError, match="bag"):
        summary_from_bag(folder, None)


def test_a_bag_of_format_3_keeps_its_activity_changes_and_has_no_task_switches() -> None:
    from types import SimpleNamespace

    from aita_sim.analysis.summary import robot_counts

    old = SimpleNamespace(robot_switches=[2, 4])  # format 3 counted activity changes as robot_switches
    assert list(robot_counts(old, "robot_activity_changes", "robot_switches")) == [2.0, 4.0]  # type: ignore[arg-type]
    assert robot_counts(old, "robot_task_changes") is None
