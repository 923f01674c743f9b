"""`aita run --engine inproc`, `aita plot` and `aita bench` from the command line."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest


def aita(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "aita_tools.cli", *args], capture_output=True, text=True,
                          timeout=timeout)


def test_run_writes_the_run_folder_and_prints_the_summary(tmp_path: Path) -> None:
    out = tmp_path / "run"
    result = aita("run", "--engine", "inproc", "--allocator", "gta", "--robots", "12", "--seed", "2",
                  "--steps", "200", "--set", "run.target_processed=null", "--out", str(out), "--quiet")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert (summary["allocator"], summary["robots"], summary["seed"], summary["steps"]) == ("gta", 12, 2, 200)
    assert json.loads((out / "summary.json").read_text()) == summary
    assert (out / "bag" / "metadata.yaml").is_file() and (out / "config.yaml").is_file()
    png = out / "figures" / "arena.png"
    assert png.stat().st_size > 20_000
    assert (out / "figures" / "timeseries.png").stat().st_size > 30_000
    assert f"figure: {out / 'figures' / 'timeseries.png'}" in result.stderr


def test_plot_redraws_and_animates_a_run(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert aita("run", "--engine", "inproc", "--robots", "6", "--steps", "120", "--set", "record.snapshot_every=20",
                "--out", str(out), "--quiet", "--no-figures").returncode == 0
    result = aita("plot", str(out), "--gif", "--step", "40")
    assert result.returncode == 0, result.stderr
    gif = out / "figures" / "run.gif"
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a") and gif.stat().st_size > 10_000
    # --step N has a file of its own; the time series come with every plot of a run.
    assert (out / "figures" / "arena_step40.png").is_file() and not (out / "figures" / "arena.png").exists()
    assert (out / "figures" / "timeseries.png").stat().st_size > 30_000
    assert aita("plot", str(out / "bag")).returncode == 0  # a bag folder (a recovered one too) is accepted
    assert (out / "figures" / "arena.png").is_file()
    assert aita("plot", str(tmp_path / "nothing")).returncode == 2


def test_comparing_runs_of_one_allocator_tells_them_apart(tmp_path: Path) -> None:
    for seed in (1, 2):
        assert aita("run", "--engine", "inproc", "--robots", "6", "--steps", "120", "--seed", str(seed),
                    "--out", str(tmp_path / f"s{seed}"), "--quiet", "--no-figures").returncode == 0
    result = aita("plot", str(tmp_path / "s1"), str(tmp_path / "s2"), "--out", str(tmp_path / "cmp.png"))
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "cmp.png").stat().st_size > 30_000
    import yaml

    from aita_tools.figures.compare import run_labels, run_styles

    configs = [yaml.safe_load((tmp_path / f"s{seed}" / "config.yaml").read_text()) for seed in (1, 2)]
    labels = run_labels([tmp_path / "s1", tmp_path / "s2"], configs)
    assert labels == ["s1: daita (seed=1)", "s2: daita (seed=2)"]
    styles = run_styles(["daita", "daita"])
    assert styles[0] != styles[1] and styles[0][0] != styles[1][0]


def test_smoothing_keeps_the_ends_of_a_curve() -> None:
    import numpy as np

    from aita_tools.figures.canvas import smooth

    flat = np.full(300, 836.0)
    assert np.allclose(smooth(flat, 50), 836.0)  # zero padding drew the last 25 steps near 418
    ramp = np.arange(100.0)
    assert abs(smooth(ramp, 11)[-1] - np.mean(ramp[-6:])) < 1e-9
    assert np.isnan(smooth(np.array([np.nan, np.nan]), 5)).all()


def test_run_rejects_bad_configs_before_starting(tmp_path: Path) -> None:
    result = aita("run", "--set", "radio.p_noise=7", "--out", str(tmp_path / "x"))
    assert result.returncode == 2 and "radio.p_noise" in result.stderr
    assert not (tmp_path / "x").exists()


def test_bench_prints_json_rows(tmp_path: Path) -> None:
    result = aita("bench", "--json", "--robots", "40", "--allocator", "rnd", "--steps", "50", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    row = json.loads(result.stdout.splitlines()[0])
    assert {"engine", "robots", "allocator", "steps_per_s", "robot_steps_per_s"} <= set(row)
    assert row["engine"] == "inproc" and row["robots"] == 40 and row["robot_steps_per_s"] > 0
    assert json.loads((tmp_path / "bench.json").read_text())["rows"][0]["robots"] == 40


def test_bench_gives_the_median_of_its_runs_and_lists_them(tmp_path: Path) -> None:
    result = aita("bench", "--json", "--robots", "40", "--allocator", "rnd", "--steps", "3000", "--repeat", "3",
                  "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    row = json.loads(result.stdout.splitlines()[0])
    runs = row["runs_steps_per_s"]
    assert len(runs) == 3 and row["steps_per_s"] == sorted(runs)[1]
    # The hypervisor's share of the machine meanwhile (this machine is Linux: /proc/stat is there;
    # 50 steps can end within one clock tick, which measures nothing), and each run's beside its
    # speed, so a slow run can be matched to a slow host.
    assert 0.0 <= row["host_steal"] <= 1.0
    assert len(row["runs_host_steal"]) == 3 and all(0.0 <= s <= 1.0 for s in row["runs_host_steal"])
    assert row["robot_steps_per_s"] == pytest.approx(40 * row["steps_per_s"], rel=1e-3)
    bad = aita("bench", "--robots", "40", "--repeat", "0", "--out", str(tmp_path))
    assert bad.returncode != 0 and len(bad.stderr.strip().splitlines()) == 1 and "--repeat" in bad.stderr


def test_bench_measures_a_variant_and_names_it_and_a_bad_override_is_one_line(tmp_path: Path) -> None:
    variant = "allocators.daita.gossip=own_status"
    result = aita("bench", "--json", "--robots", "40", "--allocator", "daita", "--steps", "20", "--set", variant,
                  "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    rows = [json.loads(line) for line in result.stdout.splitlines()]
    assert rows and all(r["set"] == [variant] for r in rows)
    bad = aita("bench", "--robots", "40", "--allocator", "daita", "--set", "allocators.daita.gossip=loud",
               "--out", str(tmp_path))
    assert bad.returncode != 0 and len(bad.stderr.strip().splitlines()) == 1 and "gossip" in bad.stderr


def test_a_bag_of_an_older_layout_is_named_and_not_replayed(tmp_path: Path) -> None:
    """Bags say their message layout; replaying an older one would be misread, so bag play
    refuses it by name, while metrics still decode it from its own schemas."""
    import yaml

    out = tmp_path / "run"
    assert aita("run", "--engine", "inproc", "--robots", "4", "--steps", "60", "--set", "run.target_processed=null",
                "--out", str(out), "--quiet", "--no-figures").returncode == 0
    meta_path = out / "bag" / "metadata.yaml"
    meta = yaml.safe_load(meta_path.read_text())
    assert meta["rosbag2_bagfile_information"]["custom_data"] == {"aita_bag_format": "4"}
    del meta["rosbag2_bagfile_information"]["custom_data"]  # as bags before the format key
    meta_path.write_text(yaml.safe_dump(meta))
    played = aita("bag", "play", str(out), "--limit", "1")
    assert played.returncode == 2 and "recorded in bag format 1" in played.stderr
    assert len(played.stderr.strip().splitlines()) == 1
    assert aita("metrics", str(out)).returncode == 0


def test_bags_carry_each_topics_qos_and_the_ros_distro(tmp_path: Path) -> None:
    """As rosbag2 writes them: a replay offers the snapshot transient local, as the run did."""
    import yaml
    from mcap.reader import make_reader

    out = tmp_path / "run"
    assert aita("run", "--engine", "inproc", "--robots", "3", "--steps", "30", "--set", "run.target_processed=null",
                "--out", str(out), "--quiet", "--no-figures").returncode == 0
    info = yaml.safe_load((out / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["ros_distro"] == "jazzy"
    qos = {t["topic_metadata"]["name"]: t["topic_metadata"]["offered_qos_profiles"][0]
           for t in info["topics_with_message_count"]}
    assert qos["/world/snapshot"]["durability"] == "transient_local" and qos["/world/snapshot"]["depth"] == 1
    assert qos["/clock"]["durability"] == "volatile" and qos["/robot_0/status"]["reliability"] == "reliable"
    with next((out / "bag").glob("*.mcap")).open("rb") as stream:
        channels = make_reader(stream).get_summary().channels.values()
    snapshot = next(c for c in channels if c.topic == "/world/snapshot")
    assert "transient_local" in snapshot.metadata["offered_qos_profiles"]


def test_bags_show_the_arena_to_a_replay(tmp_path: Path) -> None:
    """Beside every snapshot the bag holds the viewers' poses, markers (robots, walls, nest
    areas) and the resources' point cloud (coloured by stage), so Foxglove's or RViz's 3D panel
    shows the arena on replay."""
    from rosbags.highlevel import AnyReader

    out = tmp_path / "run"
    assert aita("run", "--engine", "inproc", "--robots", "4", "--steps", "100", "--set", "run.target_processed=null",
                "--set", "record.snapshot_every=50", "--out", str(out), "--quiet", "--no-figures").returncode == 0
    with AnyReader([out / "bag"]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        markers = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()
                   if c.topic == "/world/markers"]
        clouds = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()
                  if c.topic == "/world/resources"]
        snapshot = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()
                    if c.topic == "/world/snapshot"][-1]
    assert counts["/world/poses"] == counts["/world/markers"] == counts["/world/resources"] \
        == counts["/world/snapshot"] == 3  # 0, 50, the end
    last = markers[-1]
    spaces = {m.ns for m in last.markers}
    assert spaces == {"robots", "arena", "nest areas"}
    robots = [m for m in last.markers if m.ns == "robots"]
    assert len(robots) == 1 and len(robots[0].points) == len(robots[0].colors) == 4  # one disc a robot
    assert np.allclose([(p.x, p.y) for p in robots[0].points], np.stack([snapshot.robot_x, snapshot.robot_y], axis=1))
    assert last.markers[0].header.frame_id == clouds[-1].header.frame_id == "arena"
    cloud = clouds[-1]
    # Read the points as a viewer does: by the fields the cloud declares (7: FLOAT32, 2: UINT8).
    kinds = {7: "<f4", 2: "u1"}
    layout = np.dtype({"names": [f.name for f in cloud.fields], "formats": [kinds[f.datatype] for f in cloud.fields],
                       "offsets": [f.offset for f in cloud.fields], "itemsize": cloud.point_step})
    points = np.frombuffer(bytes(cloud.data), layout)
    assert cloud.width == len(points) == 2000 and not cloud.is_bigendian
    assert np.allclose(points["x"], snapshot.resource_x) and np.allclose(points["y"], snapshot.resource_y)
    assert (points["stage"] == snapshot.resource_stage).all()
    colours = points["rgb"].view(np.uint32)  # packed 0x00RRGGBB, as RViz and Foxglove read it
    for stage in np.unique(snapshot.resource_stage):
        assert len(set(colours[snapshot.resource_stage == stage].tolist())) == 1  # one colour per stage
    assert len(set(colours.tolist())) == len(np.unique(snapshot.resource_stage))


def test_aita_metrics_prints_json_alone_and_its_summary_equals_the_runs(tmp_path: Path) -> None:
    out = tmp_path / "run"
    assert aita("run", "--engine", "inproc", "--robots", "4", "--steps", "80", "--set", "run.target_processed=null",
                "--out", str(out), "--quiet", "--no-figures").returncode == 0
    result = aita("metrics", str(out))
    assert result.returncode == 0 and "metrics:" in result.stderr
    printed = json.loads(result.stdout)  # stdout is the JSON alone
    assert printed == json.loads((out / "metrics" / "summary.json").read_text())
    assert printed == json.loads((out / "summary.json").read_text())


def test_bench_measures_one_row_per_case_and_what_recording_keeps(tmp_path: Path) -> None:
    result = aita("bench", "--json", "--robots", "40", "--allocator", "gta", "--steps", "30", "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    rows = [json.loads(line) for line in result.stdout.splitlines()]
    # One row per case: the whole-table gossip, and the own-status variant naming itself.
    assert [(r["allocator"], r.get("set")) for r in rows] == [("gta", None),
                                                              ("gta", ["allocators.gta.gossip=own_status"])]
    result = aita("bench", "--json", "--robots", "40", "--allocator", "daita", "--steps", "30", "--out", str(tmp_path))
    rows = [json.loads(line) for line in result.stdout.splitlines()]
    recorded = [r for r in rows if r.get("recorded")]
    # Whole tables, own status, own status with the radio's receiver draws, and the recorded run.
    assert [r.get("set") for r in rows if not r.get("recorded")] == [
        None, ["allocators.daita.gossip=own_status"], ["allocators.daita.gossip=own_status", "radio.draws=receivers"]]
    assert len(rows) == 4 and len(recorded) == 1 and "set" not in recorded[0]
    assert 0 < recorded[0]["recorded_share"] and recorded[0]["unrecorded_steps_per_s"] > 0
