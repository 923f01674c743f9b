"""Watching a run: a Foxglove WebSocket client receives the arena's markers from a live node
set and from a replay; `aita bag play` delivers a whole bag to ROS subscribers waiting when it
starts, also at 50x."""
from __future__ import annotations

import json
import os
import signal
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = [pytest.mark.ros, pytest.mark.slow]

# As from a fresh shell: each run claims a ROS domain of its own.
FRESH_ENV = {k: v for k, v in os.environ.items() if k != "ROS_DOMAIN_ID"}
SUBPROTOCOL = "foxglove.sdk.v1"  # foxglove-sdk's name for the foxglove.websocket.v1 protocol


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def aita(*args: str, env: dict[str, str] | None = None) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, "-m", "aita_tools.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env or FRESH_ENV)


def inproc_run(out: Path, steps: int) -> Path:
    done = subprocess.run([sys.executable, "-m", "aita_tools.cli", "run", "--engine", "inproc", "--robots", "4",
                           "--steps", str(steps), "--set", "run.target_processed=null", "--quiet", "--no-figures",
                           "--out", str(out)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return out


def receive(port: int, topics: set[str], until: dict[str, int], timeout_s: float = 60) -> dict[str, list[bytes]]:
    """Connect as the Foxglove app does, subscribe to ``topics`` as they are advertised and
    collect their messages until each topic in ``until`` has that many (or the server closes)."""
    from websockets.exceptions import ConnectionClosed
    from websockets.sync.client import connect

    deadline = time.monotonic() + timeout_s
    while True:
        try:
            ws = connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL], open_timeout=2)
            break
        except OSError:
            assert time.monotonic() < deadline, "no Foxglove server"
            time.sleep(0.2)  # the server is not listening yet: poll until it is
    got: dict[str, list[bytes]] = {t: [] for t in topics}
    subscriptions: dict[int, str] = {}
    with ws:
        try:
            while time.monotonic() < deadline and any(len(got[t]) < n for t, n in until.items()):
                frame = ws.recv(timeout=max(0.1, deadline - time.monotonic()))
                if isinstance(frame, str):
                    message = json.loads(frame)
                    for channel in message.get("channels", []) if message["op"] == "advertise" else []:
                        assert channel["encoding"] == "cdr" and channel["schemaEncoding"] == "ros2msg"
                        if channel["topic"] in topics:
                            subscriptions[len(subscriptions)] = channel["topic"]
                            ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                                {"id": len(subscriptions) - 1, "channelId": channel["id"]}]}))
                elif frame[0] == 1:  # message data: opcode, subscription id, log time, CDR payload
                    subscription, _stamp = struct.unpack_from("<IQ", frame, 1)
                    got[subscriptions[subscription]].append(bytes(frame[13:]))
        except (ConnectionClosed, TimeoutError):
            pass
    return got


def markers_of(payload: bytes) -> list:
    from rclpy.serialization import deserialize_message
    from visualization_msgs.msg import MarkerArray

    return list(deserialize_message(payload, MarkerArray).markers)


def test_a_live_run_shows_its_arena_in_foxglove(tmp_path: Path) -> None:
    port = free_port()
    out = tmp_path / "live"
    launcher = aita("run", "--engine", "ros", "--robots", "4", "--steps", "100000", "--set",
                    "run.target_processed=null", "--quiet", "--no-figures", "--foxglove", str(port), "--out", str(out))
    try:
        got = receive(port, {"/world/markers", "/clock", "/world/demand_supply"},
                      until={"/world/markers": 2, "/clock": 5, "/world/demand_supply": 5})
    finally:
        launcher.send_signal(signal.SIGINT)
        _, stderr = launcher.communicate(timeout=60)
    assert len(got["/world/markers"]) >= 2 and len(got["/clock"]) >= 5, stderr[-2000:]
    markers = markers_of(got["/world/markers"][-1])
    assert {m.ns for m in markers} >= {"robots", "arena"} and {m.header.frame_id for m in markers} == {"arena"}
    assert f"ws://127.0.0.1:{port}" in stderr


def test_a_replay_shows_every_snapshot_in_foxglove(tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader

    run = inproc_run(tmp_path / "run", 300)
    with AnyReader([run / "bag"]) as reader:
        recorded = sum(c.msgcount for c in reader.connections if c.topic == "/world/markers")
    port = free_port()
    play = aita("bag", "play", str(run), "--rate", "20", "--foxglove", str(port), "--wait-for", "2")
    try:
        got = receive(port, {"/world/markers", "/world/resources", "/clock"},
                      until={"/world/markers": recorded, "/world/resources": recorded, "/clock": 301})
    finally:
        _, stderr = play.communicate(timeout=60)
    assert play.returncode == 0, stderr
    assert len(got["/world/markers"]) == recorded == 7 and len(got["/clock"]) == 301, stderr
    assert len(got["/world/resources"]) == recorded  # the resources' point cloud beside every snapshot


def test_bag_play_delivers_the_whole_bag_to_waiting_subscribers_at_high_rates(tmp_path: Path) -> None:
    """A subscriber waiting before the replay gets every message of its topics, at 50x."""
    import rclpy
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rosbags.highlevel import AnyReader
    from rosgraph_msgs.msg import Clock

    from aita_allocators.ros import dds
    from aita_msgs.msg import RobotStatus, WorldSnapshot

    run = inproc_run(tmp_path / "run", 500)
    topics = {"/clock": Clock, "/world/snapshot": WorldSnapshot, "/robot_0/status": RobotStatus}
    with AnyReader([run / "bag"]) as reader:
        recorded = {c.topic: c.msgcount for c in reader.connections if c.topic in topics}
    env = dict(FRESH_ENV)
    containment = dds.contain(env)  # a domain of this test's own, for the player and the subscriber
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=containment.domain_id)
    node = rclpy.create_node("waiting_subscriber", context=context)
    got = {t: 0 for t in topics}

    def count(topic: str):
        def on_message(_msg) -> None:
            got[topic] += 1
        return on_message

    for topic, cls in topics.items():
        durability = DurabilityPolicy.TRANSIENT_LOCAL if topic == "/world/snapshot" else DurabilityPolicy.VOLATILE
        # Keeping every sample, as a recorder does: a reader's own history of ten overflowed when
        # the host was slow and lost a few of the 50x clock (the player had sent them all).
        node.create_subscription(cls, topic, count(topic), QoSProfile(
            history=HistoryPolicy.KEEP_ALL, durability=durability, reliability=ReliabilityPolicy.RELIABLE))
    from rclpy.executors import SingleThreadedExecutor

    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    play = aita("bag", "play", str(run), "--rate", "50", "--wait-for", "3", "--topics", *topics, env=env)
    try:
        deadline = time.monotonic() + 60
        while play.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        for _ in range(20):  # what the player sent before it exited may still be arriving
            executor.spin_once(timeout_sec=0.05)
    finally:
        _, stderr = play.communicate(timeout=30)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        del containment
    assert play.returncode == 0, stderr
    assert got == recorded, (got, recorded, stderr)
    assert recorded["/clock"] == 501
