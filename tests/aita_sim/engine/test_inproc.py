"""The in-process engine end to end: every allocator processes resources, runs are
deterministic to the byte, the bag opens in rosbags and mcap, the summary comes from it."""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader

from aita_allocators.algorithms import available
from aita_sim import run_folder
from aita_sim.analysis.summary import summary_from_bag
from aita_sim.engine import inproc

SHORT = ["run.robots=20", "run.target_processed=3", "run.max_steps=6000"]


def run_to(tmp: Path, exp) -> tuple[Path, dict]:
    bag = run_folder.prepare(tmp, exp)
    result = inproc.run(exp, bag, progress=False)
    return bag, run_folder.write_summary(tmp, exp, "inproc", result.wall_s)


@pytest.mark.slow
@pytest.mark.parametrize("allocator", sorted(available()))
def test_every_allocator_processes_resources(tmp_path, experiment, allocator) -> None:
    exp = experiment(*SHORT, allocator=allocator)
    _, summary = run_to(tmp_path, exp)
    assert summary["processed"] >= 3 and summary["completion_step"] is not None, summary
    assert summary["allocator"] == allocator and summary["engine"] == "inproc"
    expected = {"completion_step", "processed", "mean_squared_error", "total_distance_m", "task_switches_mean",
                "perception_error_mean", "messages", "steps", "wall_s", "robots", "allocator", "seed", "engine"}
    assert expected <= set(summary)
    assert set(summary["messages"]) == {"sent", "lost", "out_of_range", "dropped_capacity", "delivered"}
    if allocator != "rnd":
        assert summary["perception_error_mean"] is not None and summary["messages"]["sent"] > 0
    if allocator == "rnd":
        assert summary["messages"]["sent"] == 0 and summary["perception_error_mean"] is None


def _canonical(value) -> bytes:
    if hasattr(value, "__dataclass_fields__"):
        return b"{" + b",".join(_canonical(getattr(value, f)) for f in value.__dataclass_fields__) + b"}"
    if hasattr(value, "tobytes"):
        return value.tobytes()
    if isinstance(value, (list, tuple)):
        return b"[" + b",".join(_canonical(v) for v in value) + b"]"
    return repr(value).encode()


def _digest(bag: Path) -> str:
    """A hash of every decoded message (CDR padding bytes are not zeroed by rclpy, so raw
    bytes may differ where the values do not)."""
    h = hashlib.sha256()
    with AnyReader([bag]) as reader:
        for connection, stamp, raw in reader.messages():
            h.update(connection.topic.encode())
            h.update(stamp.to_bytes(8, "little"))
            h.update(_canonical(reader.deserialize(raw, connection.msgtype)))
    return h.hexdigest()


def test_same_config_and_seed_give_identical_bag_content(tmp_path, experiment) -> None:
    exp = experiment("run.robots=15", "run.max_steps=400", "run.target_processed=null")
    a, _ = run_to(tmp_path / "a", exp)
    b, _ = run_to(tmp_path / "b", exp)
    assert _digest(a) == _digest(b)
    # The same file, too: every message's padding is written as zeros.
    assert next(a.glob("*.mcap")).read_bytes() == next(b.glob("*.mcap")).read_bytes()
    other = experiment("run.robots=15", "run.max_steps=400", "run.target_processed=null", seed=1)
    c, _ = run_to(tmp_path / "c", other)
    assert _digest(c) != _digest(a)


def test_writing_in_batches_of_steps_gives_the_bag_written_a_step_at_a_time(tmp_path, experiment) -> None:
    base = ["run.robots=15", "run.max_steps=333", "run.target_processed=null", "record.snapshot_every=40"]
    a, _ = run_to(tmp_path / "a", experiment(*base, "record.batch_steps=1"))
    b, _ = run_to(tmp_path / "b", experiment(*base, "record.batch_steps=100"))
    assert _digest(a) == _digest(b)
    with AnyReader([b]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts["/clock"] == 334 and counts["/world/snapshot"] == 10  # 0, 40 .. 320, the end


def test_the_bag_is_a_rosbag2_mcap_folder_readable_by_mcap_and_rosbags(tmp_path, experiment) -> None:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    exp = experiment("run.robots=8", "run.max_steps=60", "run.target_processed=null")
    bag, summary = run_to(tmp_path, exp)
    assert (bag / "metadata.yaml").is_file()
    files = list(bag.glob("*.mcap"))
    assert len(files) == 1
    with files[0].open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        seen = {schema.name for schema in reader.get_summary().schemas.values()}
        statuses = [m for _, channel, _, m in reader.iter_decoded_messages() if channel.topic == "/robot_0/status"]
    assert {"aita_msgs/msg/RobotStatus", "aita_msgs/msg/WorldSnapshot", "aita_msgs/msg/DemandSupply",
            "aita_msgs/msg/RadioStats", "rosgraph_msgs/msg/Clock"} <= seen
    assert statuses and statuses[0].robot_id == 0
    with AnyReader([bag]) as reader:
        assert reader.message_count > 60
    assert summary_from_bag(bag, None)["steps"] == 60


def test_summary_json_is_what_the_bag_says(tmp_path, experiment) -> None:
    exp = experiment("run.robots=10", "run.max_steps=300", "run.target_processed=null")
    bag, summary = run_to(tmp_path, exp)
    again = summary_from_bag(bag, exp.run.target_processed)
    saved = json.loads((tmp_path / "summary.json").read_text())
    for key, value in again.items():
        assert saved[key] == value


def test_a_run_folder_is_never_overwritten(tmp_path, experiment) -> None:
    exp = experiment("run.robots=5", "run.max_steps=5", "run.target_processed=null")
    run_to(tmp_path, exp)
    with pytest.raises(FileExistsError):
        run_folder.prepare(tmp_path, exp)
