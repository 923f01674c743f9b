"""The ROS 2 node set end to end: real processes and DDS (loopback, this session's domain).

Each allocator's short run through the node set gives exactly the in-process run's summary;
the bag opens in rosbags; the launcher leaves no process and no shared-memory file behind;
the inspection commands see the live graph; the recorder finalises its bag on SIGTERM.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from aita_allocators.algorithms import available
from aita_tools.shm import shm_files

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SHORT = ["--robots", "8", "--steps", "150", "--set", "run.target_processed=null", "--quiet", "--no-figures"]


# As from a fresh shell: every run a test starts claims a ROS domain of its own (the test
# session's domain, inherited, would put back-to-back runs on one domain, where the last
# run's participants linger in discovery for their lease).
FRESH_ENV = {k: v for k, v in os.environ.items() if k != "ROS_DOMAIN_ID"}


def aita(*args: str, timeout: float = 180) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "aita_tools.cli", *args], capture_output=True, text=True,
                          timeout=timeout, env=FRESH_ENV)


def left_behind(before: set[str]) -> set[str]:
    """Fast DDS files made since ``before`` that no process holds: what a run leaked (other DDS
    processes on the host, another test run among them, hold theirs while they live)."""
    from aita_tools.shm import held_shm_files

    return shm_files() - before - held_shm_files()


def processes_mentioning(text: str) -> list[int]:
    found = []
    for pid in os.listdir("/proc"):
        if pid.isdigit():
            try:
                if text in Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace"):
                    found.append(int(pid))
            except OSError:
                continue
    return found


@pytest.mark.parametrize("allocator", sorted(available()))
def test_ros_run_equals_the_in_process_run(tmp_path: Path, allocator: str) -> None:
    before = shm_files()
    ros = aita("run", "--engine", "ros", "--allocator", allocator, *SHORT, "--out", str(tmp_path / "ros"))
    assert ros.returncode == 0, ros.stderr[-3000:]
    inproc = aita("run", "--engine", "inproc", "--allocator", allocator, *SHORT, "--out", str(tmp_path / "inproc"))
    assert inproc.returncode == 0, inproc.stderr[-3000:]
    a, b = json.loads(ros.stdout), json.loads(inproc.stdout)
    assert a["engine"] == "ros" and b["engine"] == "inproc"
    world_log = (tmp_path / "ros" / "logs" / "world.log").read_text()  # says when a robot was late
    for key in set(a) - {"engine", "wall_s"}:
        assert a[key] == b[key], (key, a[key], b[key], world_log[-2000:])
    assert a["steps"] == 150
    # Nothing of the node set survives the launcher.
    assert processes_mentioning(str(tmp_path / "ros")) == []
    assert left_behind(before) == set()


def _bag_messages(bag: Path) -> dict[tuple[str, int], list[bytes]]:
    """Every message of a bag by (topic, stamp), its CDR bytes with the padding zeroed (Fast CDR
    leaves padding bytes as it finds them: decoded and encoded again by rosbags)."""
    from rosbags.rosbag2 import Reader

    from aita_sim.recording.bag import typestore

    store = typestore()
    out: dict[tuple[str, int], list[bytes]] = {}
    with Reader(bag) as reader:
        for connection, stamp, data in reader.messages():
            message = store.deserialize_cdr(data, connection.msgtype)
            out.setdefault((connection.topic, stamp), []).append(bytes(store.serialize_cdr(message,
                                                                                          connection.msgtype)))
    return out


@pytest.mark.parametrize("allocator, radio_draws", [("daita", "pairs"), ("psi", "pairs"), ("daita", "receivers")])
def test_both_recorders_write_the_same_bytes(tmp_path: Path, allocator: str, radio_draws: str) -> None:
    """The ROS recorder (raw bytes from the nodes, statuses from their rows) and the in-process
    recorder write byte for byte the same messages at the same stamps, on every topic (and
    the radio node draws as the in-process radio does, either way)."""
    args = [*SHORT, "--allocator", allocator, "--set", "record.status_every=5", "--set", "record.snapshot_every=25",
            "--set", f"radio.draws={radio_draws}"]
    ros = aita("run", "--engine", "ros", *args, "--out", str(tmp_path / "ros"))
    assert ros.returncode == 0, ros.stderr[-3000:]
    inproc = aita("run", "--engine", "inproc", *args, "--out", str(tmp_path / "inproc"))
    assert inproc.returncode == 0, inproc.stderr[-3000:]
    a, b = _bag_messages(tmp_path / "ros" / "bag"), _bag_messages(tmp_path / "inproc" / "bag")
    assert set(a) == set(b)
    topics = {topic for topic, _ in a}
    assert {"/robot_0/status", "/world/markers", "/world/snapshot", "/radio/stats", "/clock"} <= topics
    different = sorted(key for key in a if sorted(a[key]) != sorted(b[key]))
    assert different == [], different[:5]


def summaries_alike(tmp_path: Path, args: list[str]) -> dict:
    """Run ``args`` in both engines; their summaries must agree on everything but the engine
    and the wall time. Returns the ROS run's summary."""
    ros = aita("run", "--engine", "ros", *args, "--out", str(tmp_path / "ros"))
    assert ros.returncode == 0, ros.stderr[-3000:]
    inproc = aita("run", "--engine", "inproc", *args, "--out", str(tmp_path / "inproc"))
    assert inproc.returncode == 0, inproc.stderr[-3000:]
    a, b = json.loads(ros.stdout), json.loads(inproc.stdout)
    for key in set(a) - {"engine", "wall_s"}:
        assert a[key] == b[key], (key, a[key], b[key])
    return a


@pytest.mark.parametrize("allocator", ["gta", "psi", "threshold"])
def test_own_status_gossip_runs_alike_in_both_engines(tmp_path: Path, allocator: str) -> None:
    """Own-status packets: compact in the in-process engine, whole-roster rows on the wire
    (that know their sender only); the robots believe the same either way."""
    args = [*SHORT, "--allocator", allocator, "--set", f"allocators.{allocator}.gossip=own_status",
            "--set", "run.gone_after=40"]
    a = summaries_alike(tmp_path, args)
    assert a["steps"] == 150


@pytest.mark.parametrize("allocator", ["caita", "daita", "gta", "psi", "rnd", "threshold"])
def test_the_thesis_profile_runs_alike_in_both_engines(tmp_path: Path, allocator: str) -> None:
    """configs/thesis_code.yaml (holds, waits, random walks, own-status gossip, ...): long
    enough for foragers to drop after their waits and processors to hold and carry."""
    args = ["thesis_code.yaml", "--allocator", allocator, "--robots", "8", "--steps", "900",
            "--set", "run.target_processed=null", "--quiet", "--no-figures"]
    a = summaries_alike(tmp_path, args)
    assert a["steps"] == 900 and a["total_distance_m"] > 0


def test_the_ros_bag_opens_in_rosbags(tmp_path: Path) -> None:
    from rosbags.highlevel import AnyReader

    out = tmp_path / "run"
    assert aita("run", "--engine", "ros", *SHORT, "--out", str(out)).returncode == 0
    with AnyReader([out / "bag"]) as reader:
        topics = {c.topic for c in reader.connections}
        assert {"/clock", "/world/demand_supply", "/world/snapshot", "/radio/stats", "/robot_0/status"} <= topics
        assert reader.message_count > 150 * 3
    info = aita("bag", "info", str(out))
    assert info.returncode == 0 and "/world/demand_supply" in info.stdout and "Count: 151" in info.stdout


def test_inspection_commands_see_the_live_node_set(tmp_path: Path) -> None:
    out = tmp_path / "live"
    launcher = subprocess.Popen([sys.executable, "-m", "aita_tools.cli", "run", "--engine", "ros", "--robots", "6",
                                 "--steps", "100000", "--set", "run.target_processed=null", "--quiet",
                                 "--no-figures", "--out", str(out)], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, env=FRESH_ENV)
    try:
        deadline = time.monotonic() + 60
        nodes: list[str] = []
        while time.monotonic() < deadline:
            if (out / "ros_domain").is_file():
                nodes = aita("node", "list", "--run", str(out)).stdout.split()
                if "/world" in nodes and len(nodes) >= 10:
                    break
            time.sleep(0.5)
        assert {"/world", "/radio", "/nest", "/recorder"} <= set(nodes)
        assert {f"/robot_{i}" for i in range(6)} <= set(nodes)
        topics = aita("topic", "list", "-t", "--run", str(out)).stdout
        assert "/world/sensing [aita_msgs/msg/WorldSensing]" in topics
        assert "/radio/delivery [aita_msgs/msg/RadioDelivery]" in topics
        assert "/robots/status [aita_msgs/msg/RobotStatuses]" in topics
        # The world (assignment), the radio (broadcast) and the recorder; the inspector's own
        # discovery may take a while to list every endpoint, so ask until it does (bounded).
        for _ in range(10):
            info = aita("topic", "info", "/robots/status", "--run", str(out)).stdout
            if "Subscription count: 3" in info:
                break
        assert "Type: aita_msgs/msg/RobotStatuses" in info and "Subscription count: 3" in info, info
        # The first message says the run is stepping (the graph can be complete before).
        echo = aita("topic", "echo", "/world/demand_supply", "--run", str(out), "--count", "1").stdout
        assert "demand:" in echo and "processed:" in echo
        hz = aita("topic", "hz", "/clock", "--run", str(out), "--duration", "3").stdout
        assert "average rate:" in hz and float(hz.split()[2]) > 5
    finally:
        launcher.send_signal(signal.SIGINT)
        launcher.wait(timeout=60)
    assert processes_mentioning(str(out)) == []
    # Interrupted, the recorder still finalised a readable bag.
    assert aita("bag", "info", str(out)).returncode == 0


def test_the_recorder_finalises_its_bag_on_sigterm(tmp_path: Path, experiment) -> None:
    import rclpy
    import yaml
    from rclpy.serialization import serialize_message

    from aita_allocators import graph
    from aita_allocators.ros import qos
    from aita_allocators.ros.seal import Sealer, create_run_key
    from aita_sim.recording import messages

    config = tmp_path / "config.yaml"
    exp = experiment("run.robots=3")
    config.write_text(yaml.safe_dump(dict(exp.raw)))
    sealer = Sealer(create_run_key(tmp_path).read_bytes())
    recorder = subprocess.Popen([sys.executable, "-m", "aita_tools.recorder_node", "--config", str(config),
                                 "--bag", str(tmp_path / "bag")], stderr=subprocess.PIPE)
    rclpy.init()
    node = rclpy.create_node("fake_world")
    from aita_msgs.msg import DemandSupply

    pub = node.create_publisher(DemandSupply, graph.DEMAND_SUPPLY, qos.COUNTERS)
    try:
        deadline = time.monotonic() + 30
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.1)
        for step in range(25):
            msg = messages.demand_supply(step, 0.1, [1.0, 2.0, 3.0], [0, 1, 2], step)
            pub.publish(sealer.seal(graph.DEMAND_SUPPLY, serialize_message(msg)))
        pub.wait_for_all_acked()
        recorder.send_signal(signal.SIGTERM)
        assert recorder.wait(timeout=30) == 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        if recorder.poll() is None:
            recorder.kill()
    from aita_sim.analysis.summary import read_series

    series = read_series(tmp_path / "bag")
    # SIGTERM means stop now: what the recorder had taken is in a finalised bag, in order, from
    # the first step (on a quiet host all 25; on a loaded one the last may still be in flight).
    assert len(series.steps) >= 1 and list(series.steps) == list(range(len(series.steps)))


class Forger:
    """A node outside the run, on its domain, that follows the run's step and every few
    milliseconds publishes well-formed forgeries on every topic of the run (fresh ones and
    real messages with their content changed), replays real messages byte for byte, calls
    and answers the nest's report service, and tries to change a node's parameters."""

    def __init__(self, domain: int, robots: int) -> None:
        import rclpy
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock

        from aita_allocators import graph
        from aita_msgs import msg as m
        from aita_msgs.srv import Report

        self.rclpy, self.m, self.graph, self.n = rclpy, m, graph, robots
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node("forger", context=self.context)
        # Reliable and transient local: compatible with every reader of the run.
        q = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.types = {graph.STATUSES: m.RobotStatuses, graph.SENSING: m.WorldSensing, graph.DELIVERY: m.RadioDelivery,
                      graph.SNAPSHOT: m.WorldSnapshot, graph.DEMAND_SUPPLY: m.DemandSupply,
                      graph.RADIO_STATS: m.RadioStats, graph.NEST_VIEW: m.DemandSupply, graph.FINISHED: m.WorldStep,
                      graph.NEST_READY: m.NestReady, graph.RECORDER_READY: m.RecorderReady,
                      graph.ROBOTS_READY: m.RobotsReady, graph.RADIO_READY: m.RadioReady, graph.CLOCK: Clock}
        self.pubs = {topic: self.node.create_publisher(cls, topic, q) for topic, cls in self.types.items()}
        self.step = 0
        self.real: dict[str, bytes] = {}
        self.node.create_subscription(m.WorldSensing, graph.SENSING, self._follow, q)
        for topic in (graph.STATUSES, graph.SENSING, graph.DELIVERY, graph.SNAPSHOT, graph.RADIO_STATS):
            self.node.create_subscription(self.types[topic], topic, self._keeper(topic), q, raw=True)
        self.client = self.node.create_client(Report, graph.REPORT_SERVICE)
        self.node.create_service(Report, graph.REPORT_SERVICE, self._answer)
        self.report = Report
        from rcl_interfaces.srv import SetParameters

        self.set_parameters = self.node.create_client(SetParameters, "/world/set_parameters")
        self.sent = 0
        from rclpy.executors import SingleThreadedExecutor

        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def _follow(self, msg) -> None:
        self.step = int(msg.step)

    def _keeper(self, topic: str):
        def keep(data: bytes) -> None:
            if topic not in self.real:  # replayed right away, and again later
                self.pubs[topic].publish(data)
            self.real[topic] = data
        return keep

    def _answer(self, request, response):
        response.delivered, response.task, response.state = True, 2, 4
        return response

    def forge_once(self) -> None:
        """One round of forgeries for the current step."""
        m, g, k, n = self.m, self.graph, self.step, self.n
        status = m.StatusRows(robot_id=[3], live=[True], task=[2], state=[4], go_home=[False], x=[1.0], y=[1.0],
                              theta=[0.0], carrying=[False], work_done=[0] * 3, demand_belief=[0.0] * 3,
                              allocator_data=[0.0] * 4, known_count=[0])
        self.pubs[g.STATUSES].publish(m.RobotStatuses(step=k, statuses=status))
        self.pubs[g.SENSING].publish(m.WorldSensing(step=k, live=[True] * n, carrying=[False] * n, area=[0] * n,
                                                    x=[1.0] * n, y=[1.0] * n, theta=[0.0] * n, work_done=[0] * 3 * n))
        self.pubs[g.DELIVERY].publish(m.RadioDelivery(step=k + 1, packet=[0] + [-1] * (n - 1), statuses=status))
        self.pubs[g.SNAPSHOT].publish(m.WorldSnapshot(step=k, robot_x=[0.0] * n, robot_y=[0.0] * n,
                                                      robot_theta=[0.0] * n, robot_task=[2] * n, robot_state=[4] * n,
                                                      robot_carrying=[False] * n, robot_active=[True] * n,
                                                      robot_distance=[0.0] * n, robot_activity_changes=[0] * n,
                                                      robot_task_changes=[0] * n))
        self.pubs[g.DEMAND_SUPPLY].publish(m.DemandSupply(step=k, processed=999))
        self.pubs[g.NEST_VIEW].publish(m.DemandSupply(step=k - k % 10, processed=999))
        self.pubs[g.RADIO_STATS].publish(m.RadioStats(step=k, sent=1000, delivered=1000))
        self.pubs[g.FINISHED].publish(m.WorldStep(step=k))
        self.pubs[g.NEST_READY].publish(m.NestReady(pid=os.getpid() + self.sent))
        self.pubs[g.RECORDER_READY].publish(m.RecorderReady(pid=os.getpid()))
        self.pubs[g.ROBOTS_READY].publish(m.RobotsReady(pid=os.getpid(), robots=list(range(n))))
        self.pubs[g.RADIO_READY].publish(m.RadioReady(pid=os.getpid()))
        self.pubs[g.CLOCK].publish(self.types[g.CLOCK]())
        for topic, data in self.real.items():
            self.pubs[topic].publish(data)  # a replayed copy
            changed = bytearray(data)
            changed[-2] ^= 0xFF  # the real seal over changed content
            self.pubs[topic].publish(bytes(changed))
        if self.client.service_is_ready():
            self.client.call_async(self.report.Request(step=k, robot_id=3, task=2, state=4))
        if self.sent % 20 == 0 and self.set_parameters.service_is_ready():
            from rcl_interfaces.msg import Parameter, ParameterValue
            from rcl_interfaces.srv import SetParameters

            value = ParameterValue(type=4, string_value="/tmp/other.yaml")
            self.set_parameters.call_async(SetParameters.Request(parameters=[Parameter(name="config_file",
                                                                                       value=value)]))
        self.sent += 1

    def spin(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.002)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


@pytest.mark.parametrize("allocator", ["daita", "caita"])
def test_forged_and_replayed_messages_leave_the_run_as_it_was(tmp_path: Path, allocator: str) -> None:
    """Only the run's own endpoints are heard: a forger on the run's domain (well-formed
    forgeries on every aita_msgs topic, /clock and the report service, real messages changed
    or replayed, a rival report server, parameter changes) leaves the run's summary equal to
    the clean in-process run's; every kind it tried is counted in summary.json's rejected."""
    from rosbags.highlevel import AnyReader

    from aita_allocators import graph

    out = tmp_path / "ros"
    # Two robot processes (the default): the forger's endpoints inflate every count a process
    # could go by, so the run must start on its sealed announcements alone.
    args = ["--robots", "6", "--steps", "400", "--allocator", allocator, "--set", "run.target_processed=null",
            "--quiet", "--no-figures"]
    launcher = subprocess.Popen([sys.executable, "-m", "aita_tools.cli", "run", "--engine", "ros", *args,
                                 "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                env=FRESH_ENV)
    deadline = time.monotonic() + 60
    while not (out / "ros_domain").is_file() and time.monotonic() < deadline:
        time.sleep(0.2)
    forger = Forger(int((out / "ros_domain").read_text()), 6)
    try:
        while launcher.poll() is None and time.monotonic() < deadline + 180:
            forger.forge_once()
            forger.spin(0.01)
    finally:
        forger.close()
    stdout, stderr = launcher.communicate(timeout=60)
    assert launcher.returncode == 0, stderr[-3000:]
    assert forger.sent > 20 and len(forger.real) >= 4
    inproc = aita("run", "--engine", "inproc", *args, "--out", str(tmp_path / "inproc"))
    a, b = json.loads(stdout), json.loads(inproc.stdout)
    for key in set(a) - {"engine", "wall_s", "rejected"}:
        assert a[key] == b[key], (key, a[key], b[key])
    rejected = a["rejected"]
    expected = {graph.STATUSES, graph.SENSING, graph.SNAPSHOT, graph.DEMAND_SUPPLY, graph.RADIO_STATS,
                graph.FINISHED, graph.RECORDER_READY, graph.ROBOTS_READY, "/world/set_parameters"}
    expected |= {graph.DELIVERY, graph.RADIO_READY} if allocator == "daita" else {graph.NEST_READY, graph.NEST_VIEW,
                                                                graph.REPORT_SERVICE}
    assert expected <= set(rejected), rejected
    assert json.loads((out / "summary.json").read_text())["rejected"] == rejected
    logs = "".join(p.read_text() for p in (out / "logs").glob("*.log"))
    assert "not from this run" in logs and "replayed" in logs
    with AnyReader([out / "bag"]) as reader:  # /clock in the bag is the run's own, step by step
        clocks = [reader.deserialize(raw, c.msgtype).clock.sec for c, _, raw in reader.messages()
                  if c.topic == graph.CLOCK]
    assert len(clocks) == 401
    assert not (out / "run.key").exists()  # the key lives only as long as the run


def test_two_runs_at_once_never_see_each_other(tmp_path: Path) -> None:
    """Each run claims its own ROS domain; run side by side, both give their own in-process
    summaries (a crossed topic would change the numbers or stall the lock step)."""
    before = shm_files()
    args = ["run", "--engine", "ros", "--robots", "5", "--steps", "150", "--set", "run.target_processed=null",
            "--quiet", "--no-figures"]
    env = {k: v for k, v in os.environ.items() if k != "ROS_DOMAIN_ID"}  # as from a fresh shell
    runs = {seed: subprocess.Popen([sys.executable, "-m", "aita_tools.cli", *args, "--seed", str(seed),
                                    "--out", str(tmp_path / f"ros{seed}")], stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True, env=env) for seed in (1, 2)}
    results = {seed: p.communicate(timeout=300) for seed, p in runs.items()}
    domains = {(tmp_path / f"ros{seed}" / "ros_domain").read_text() for seed in runs}
    assert len(domains) == 2
    for seed, (stdout, stderr) in results.items():
        assert runs[seed].returncode == 0, stderr[-2000:]
        inproc = aita(*args, "--engine", "inproc", "--seed", str(seed), "--out", str(tmp_path / f"in{seed}"))
        a, b = json.loads(stdout), json.loads(inproc.stdout)
        assert {k: a[k] for k in a if k not in ("engine", "wall_s")} == {k: b[k] for k in b
                                                                          if k not in ("engine", "wall_s")}
    assert left_behind(before) == set()


def test_a_failed_start_leaves_nothing_behind(tmp_path: Path) -> None:
    """A node that dies at start (here: a config file the nodes cannot read) makes the launcher
    report the failure and stop every other process."""
    import yaml

    from aita_sim import run_folder
    from aita_tools.config_files import load_experiment
    from aita_tools.errors import UserError
    from aita_tools.launcher import run_ros

    before = shm_files()
    exp = load_experiment("default.yaml", ["run.robots=4", "run.max_steps=50", "ros.startup_timeout_s=20"])
    out = tmp_path / "broken"
    run_folder.prepare(out, exp)
    (out / "config.yaml").write_text(yaml.safe_dump({"run": {"robots": "four"}}))
    with pytest.raises(UserError, match="world node stopped|did not come up"):
        run_ros(exp, out, progress=False)
    assert processes_mentioning(str(out)) == []
    assert left_behind(before) == set()


def test_robots_killed_mid_run_leave_a_run_that_completes_like_in_process(tmp_path: Path) -> None:
    """faults.fail_at kills the failing robots' processes with SIGKILL; the world stops waiting
    for them, the others count them gone, the run completes and equals the in-process run."""
    args = ["--robots", "6", "--steps", "400", "--set", "run.target_processed=null", "--set", "faults.fail_at=150",
            "--set", "faults.fail_robots=[2, 4]", "--set", "run.gone_after=100", "--quiet", "--no-figures"]
    before = shm_files()
    ros = aita("run", "--engine", "ros", *args, "--out", str(tmp_path / "ros"))
    assert ros.returncode == 0, ros.stderr[-3000:]
    inproc = aita("run", "--engine", "inproc", *args, "--out", str(tmp_path / "inproc"))
    a, b = json.loads(ros.stdout), json.loads(inproc.stdout)
    for key in set(a) - {"engine", "wall_s"}:
        assert a[key] == b[key], (key, a[key], b[key])
    assert a["steps"] == 400
    assert (tmp_path / "ros" / "logs" / "robot_2.log").is_file()  # they had processes of their own
    assert processes_mentioning(str(tmp_path / "ros")) == []
    assert left_behind(before) == set()  # the killed processes' shared memory was cleaned
    from rosbags.highlevel import AnyReader

    with AnyReader([tmp_path / "ros" / "bag"]) as reader:
        steps = [reader.deserialize(raw, c.msgtype).step for c, _, raw in reader.messages()
                 if c.topic == "/robot_2/status"]
    assert steps and max(steps) == 150  # the bag shows robot 2 falling silent at its failure


@pytest.mark.parametrize("allocator", ["caita", "daita"])
def test_the_nest_killed_and_respawned_mid_run(tmp_path: Path, allocator: str) -> None:
    """faults.nest_down_at SIGKILLs the nest process and nest_up_at respawns it: CAITA robots
    keep their assignments while it is down and are served again after; DAITA is unaffected;
    both runs equal the in-process runs with the same outage."""
    args = ["--robots", "8", "--steps", "700", "--allocator", allocator, "--set", "run.target_processed=null",
            "--set", "faults.nest_down_at=200", "--set", "faults.nest_up_at=450", "--quiet", "--no-figures"]
    ros = aita("run", "--engine", "ros", *args, "--out", str(tmp_path / "ros"), timeout=300)
    assert ros.returncode == 0, ros.stderr[-3000:]
    inproc = aita("run", "--engine", "inproc", *args, "--out", str(tmp_path / "inproc"))
    a, b = json.loads(ros.stdout), json.loads(inproc.stdout)
    for key in set(a) - {"engine", "wall_s"}:
        assert a[key] == b[key], (key, a[key], b[key])
    if allocator == "caita":
        from rosbags.highlevel import AnyReader

        with AnyReader([tmp_path / "ros" / "bag"]) as reader:
            views = [reader.deserialize(raw, c.msgtype).step for c, _, raw in reader.messages()
                     if c.topic == "/nest/demand_supply"]
        assert views and not [s for s in views if 200 <= s < 450]  # nobody there to publish
        assert max(views) >= 690  # the respawned nest serves again


def test_a_stalled_robot_is_marked_unresponsive_and_readmitted_when_it_resumes(tmp_path: Path) -> None:
    """SIGSTOP one robot's process past the lock-step timeout: the world goes on without it;
    SIGCONT: it answers again and is readmitted; the run completes."""
    out = tmp_path / "ros"
    launcher = subprocess.Popen([sys.executable, "-m", "aita_tools.cli", "run", "--engine", "ros", "--robots", "4",
                                 "--steps", "1500", "--set", "run.target_processed=null", "--set",
                                 "ros.robot_processes_per_host=4", "--set", "ros.min_robots_per_process=1",
                                 "--set", "ros.memory_sample_s=0.1",
                                 "--set", "ros.step_timeout_s=1.0", "--set",
                                 "ros.resend_s=0.2", "--set", "ros.report_timeout_s=0.5", "--quiet", "--no-figures",
                                 "--out", str(out)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                env=FRESH_ENV)
    try:
        deadline = time.monotonic() + 90
        robot = []
        while not robot and time.monotonic() < deadline:
            time.sleep(0.2)
            robot = [pid for pid in processes_mentioning(str(out))
                     if "--robots\x002\x00" in Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace")]
        assert robot, "robot 2's process did not start"
        samples = out / "logs" / "memory.csv"  # its step column follows the world's progress
        while time.monotonic() < deadline and not (
                samples.is_file() and any(int(r.split(",")[1]) >= 100 for r in samples.read_text().split()[1:])):
            time.sleep(0.1)
        os.kill(robot[0], signal.SIGSTOP)
        time.sleep(2.5)
        os.kill(robot[0], signal.SIGCONT)
        stdout, stderr = launcher.communicate(timeout=180)
    finally:
        if launcher.poll() is None:
            launcher.kill()
            launcher.wait()
    assert launcher.returncode == 0, stderr[-3000:]
    assert json.loads(stdout)["steps"] == 1500
    log = (out / "logs" / "world.log").read_text()
    # On a loaded host other robots may be late in the same step: robot 2 is among those named.
    marked = [line.split("robots ", 1)[1].split(" unresponsive")[0].split() for line in log.splitlines()
              if " unresponsive, going on" in line]
    assert any("2" in ids for ids in marked), log[-2000:]
    assert "robot 2 answered again, readmitted" in log


def test_a_bag_cut_by_sigkill_is_recovered(tmp_path: Path, experiment) -> None:
    """SIGKILL leaves no metadata.yaml and no MCAP summary; `aita bag recover` salvages every
    complete chunk (all but at most the last)."""
    import numpy as np
    import rclpy
    import yaml
    from rclpy.serialization import serialize_message
    from rosbags.highlevel import AnyReader

    from aita_allocators import graph
    from aita_allocators.ros import qos
    from aita_allocators.ros.seal import Sealer, create_run_key
    from aita_msgs.msg import WorldSnapshot

    config = tmp_path / "config.yaml"
    config.write_text(yaml.safe_dump(dict(experiment("run.robots=2").raw)))
    sealer = Sealer(create_run_key(tmp_path).read_bytes())  # the recorder hears only sealed messages
    bag = tmp_path / "bag"
    recorder = subprocess.Popen([sys.executable, "-m", "aita_tools.recorder_node", "--config", str(config),
                                 "--bag", str(bag)], stderr=subprocess.PIPE)
    rclpy.init()
    node = rclpy.create_node("fake_world_big")
    pub = node.create_publisher(WorldSnapshot, graph.SNAPSHOT, qos.COUNTERS)
    before = shm_files()
    try:
        deadline = time.monotonic() + 30
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.1)
        # ~20 kB each: several 1 MiB chunks. Fewer than the recorder's 100-sample reader history: a
        # recorder slowed by a loaded host must not lose the first of the burst (seen: 20 lost of 120).
        for step in range(90):
            snap = WorldSnapshot(step=step, robot_x=[0.0, 1.0], robot_y=[0.0, 1.0], robot_theta=[0.0, 0.0],
                                 robot_task=[0, -1], robot_state=[4, 0], robot_carrying=[False, False],
                                 robot_active=[True, True], robot_distance=[0.0, 0.0], robot_activity_changes=[0, 0],
                                 robot_task_changes=[0, 0])
            snap.resource_x = np.random.default_rng(step).uniform(size=2500).astype(np.float32)
            snap.resource_y = snap.resource_x
            snap.resource_stage = np.zeros(2500, np.uint8)
            pub.publish(sealer.seal(graph.SNAPSHOT, serialize_message(snap)))
        pub.wait_for_all_acked()
        # Wait until the recorder has written most of the 90 snapshots (with the viewers' markers
        # built from each, about 120 kB apiece: 11 MB in all).
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and sum(f.stat().st_size for f in bag.glob("*.mcap")) < 8_000_000:
            time.sleep(0.1)  # polling the file the recorder writes, bounded by the deadline
        recorder.kill()
        recorder.wait(timeout=10)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        if recorder.poll() is None:  # the test failed before its SIGKILL: leave no recorder behind
            recorder.kill()
            recorder.wait(timeout=10)
    assert not (bag / "metadata.yaml").exists()
    assert aita("bag", "info", str(bag)).returncode == 2  # a clear error, not a traceback
    result = aita("bag", "recover", str(bag))
    assert result.returncode == 0, result.stderr
    with AnyReader([tmp_path / "bag-recovered"]) as reader:
        snapshots = [c for c in reader.connections if c.topic == graph.SNAPSHOT]
        steps = [reader.deserialize(raw, c.msgtype).step for c, _, raw in reader.messages(connections=snapshots)]
    assert len(steps) >= 60 and steps == sorted(steps) and steps[0] == 0
    from aita_tools.shm import clean_shm

    clean_shm(before)  # the killed recorder's shared memory


@pytest.mark.parametrize("sig, group", [(signal.SIGINT, False), (signal.SIGTERM, False), (signal.SIGINT, True)])
def test_a_signal_to_the_launcher_stops_the_run_and_keeps_what_ran(tmp_path: Path, sig: int, group: bool) -> None:
    """SIGINT or SIGTERM to the launcher alone (SIGINT arriving at a launcher started as a
    background job, which a shell starts with SIGINT ignored), or Ctrl-C to the whole process
    group: every process stops within 10 s, nothing is respawned, the bag is finalised and
    summarised with "interrupted"."""
    out = tmp_path / "ros"

    def as_background_job() -> None:
        if group:
            os.setsid()  # a terminal's foreground group of its own, Ctrl-C reaches all of it
        else:
            signal.signal(signal.SIGINT, signal.SIG_IGN)

    launcher = subprocess.Popen([sys.executable, "-m", "aita_tools.cli", "run", "--engine", "ros", "--robots", "6",
                                 "--steps", "100000", "--set", "run.target_processed=null", "--set",
                                 "ros.memory_sample_s=0.2", "--quiet", "--no-figures", "--out", str(out)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=FRESH_ENV,
                                preexec_fn=as_background_job)
    try:
        memory = out / "logs" / "memory.csv"  # its step column follows the world's progress
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and launcher.poll() is None:
            rows = memory.read_text().splitlines() if memory.is_file() else []
            if len(rows) > 1 and int(rows[-1].split(",")[1]) >= 200:
                break
            time.sleep(0.2)
        assert launcher.poll() is None, launcher.communicate()[1][-2000:]
        if group:
            os.killpg(launcher.pid, sig)
        else:
            launcher.send_signal(sig)
        stopped_at = time.monotonic()
        stdout, stderr = launcher.communicate(timeout=30)
    finally:
        if launcher.poll() is None:
            launcher.kill()
    assert time.monotonic() - stopped_at < 10
    assert launcher.returncode == 128 + sig, stderr[-2000:]
    last = stderr.strip().splitlines()[-1]
    assert last.startswith("aita run: interrupted at step ") and last.endswith(f"; partial run in {out}"), stderr
    assert "respawning" not in stderr and "Traceback" not in stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["steps"] >= 200
    assert f"at step {summary['steps']};" in last
    assert processes_mentioning(str(out)) == []
