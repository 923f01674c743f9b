"""The ROS 2 engine's launcher (the project's own ``ros2 launch``): starts the node set as
separate processes, waits for the run to end, stops everything by PID.

Processes: the recorder, the nest, the radio (allocators that talk), the robots in
``ros.robot_processes_per_host`` groups a host (one EventsExecutor each), and the world, which waits
for the complete graph before stepping. Children die with the launcher (PR_SET_PDEATHSIG)
and run on this run's own ROS domain, on loopback only. The run's key (``run.key``, see
:mod:`aita_allocators.ros.seal`) is written before the first process starts and removed
when the last has stopped.

With ``ros.hosts`` (``aita run --hosts``), the robot groups placed on other hosts are
started through each host's launch prefix as :mod:`aita_tools.remote_group` processes, fed the
run on their stdin and stopped by closing it; DDS is opened to the named hosts' addresses
only (RUN/dds/HOST.xml, see :func:`aita_allocators.ros.dds.hosts_profile`).
"""
from __future__ import annotations

import os
import queue
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from aita_allocators.placement import Hosts, RemoteHost
from aita_allocators.ros import dds
from aita_allocators.ros.pinning import REJECTED_DIR
from aita_allocators.ros.seal import create_run_key
from aita_sim.engine.progress import RunProgress
from aita_sim.ros import control
from aita_sim.ros.layout import robot_processes
from aita_tools.errors import Interrupted, UserError
from aita_tools.interrupts import StopRequest
from aita_tools.processes import spawn_node, spawn_remote, stop
from aita_tools.remote_group import REJECTED_LINE, Bundle
from aita_tools.resident_memory import ResidentMemorySampler
from aita_tools.shm import clean_shm, shm_files

# Every node is started by its package's entry point (as `ros2 run PACKAGE EXECUTABLE` would).
NEST_NODE = "nest_node"


@dataclass
class NodeSet:
    """The processes of one run, by role."""

    config: Path
    ros_args: list[str]
    log_dir: Path
    processes: dict[str, subprocess.Popen[bytes]] = field(default_factory=dict)
    logs: dict[str, Path] = field(default_factory=dict)
    remote: set[str] = field(default_factory=set)  # names of processes on other hosts

    def launch(self, name: str, executable: str, *args: str, env: dict[str, str] | None = None) -> None:
        """Start one node process; its output goes to logs/NAME.log (the world's stdout is
        read by the launcher, and its stdin carries the launcher's acknowledgements); ``env``
        adds to the environment it inherits."""
        log = self.log_dir / f"{name}.log"
        self.logs[name] = log
        handle = log.open("ab")
        world = name == "world"
        try:
            self.processes[name] = spawn_node(executable, ["--config", str(self.config), *args, *self.ros_args], env,
                                              stdout=subprocess.PIPE if world else handle, stderr=handle,
                                              stdin=subprocess.PIPE if world else subprocess.DEVNULL)
        except FileNotFoundError as error:
            raise UserError(str(error)) from None

    def launch_remote(self, name: str, host: RemoteHost, robots: list[int], bundle: Bundle) -> None:
        """Start one robot process on another host through its launch prefix and hand it the
        run on its stdin; its stdout brings back its dropped-message counts."""
        log = self.log_dir / f"{name}.log"
        self.logs[name] = log
        executable = str(Path(host.bin or Path(sys.executable).parent) / "remote_group")
        try:
            process = spawn_remote([*host.launch, executable, "--robots", ",".join(map(str, robots))],
                                   stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=log.open("ab"))
        except OSError as error:
            raise UserError(f"ros.hosts: host {host.name}: cannot run {host.launch[0]!r} ({error.strerror})") from None
        assert process.stdin is not None
        process.stdin.write(bundle.to_line())
        process.stdin.flush()
        self.processes[name] = process
        self.remote.add(name)
        folder = self.log_dir.parent / REJECTED_DIR
        threading.Thread(target=_collect_rejections, args=(process, folder, f"{host.name}-{name}"), daemon=True).start()

    def respawn_nest(self) -> None:
        """Start a nest in place of one that was killed, talking UDP only
        (:func:`aita_allocators.ros.dds.without_shared_memory`: a newcomer on the dead nest's
        shared-memory port can be left unheard by the writers that knew the old one)."""
        self.launch("nest", NEST_NODE, env={dds.UDP_ONLY_VARIABLE: "1"})

    def tell_world(self, line: str) -> None:
        """One line on the world's stdin."""
        stdin = self.processes["world"].stdin
        assert stdin is not None
        stdin.write(line.encode() + b"\n")
        stdin.flush()

    def stop_all(self) -> None:
        """Stop every process by PID (world first, recorder last so it gets everything); a
        remote one is first asked to stop by closing its stdin."""
        for name in sorted(self.processes, key=lambda n: (n == "recorder", n != "world")):
            process = self.processes[name]
            if name in self.remote and process.stdin is not None and not process.stdin.closed:
                try:
                    process.stdin.close()
                    process.wait(timeout=10)
                except (OSError, subprocess.TimeoutExpired):
                    pass
            stop(process)


def _collect_rejections(process: subprocess.Popen[bytes], folder: Path, name: str) -> None:
    # A remote process prints its robots' dropped-message counts as it stops.
    assert process.stdout is not None
    for i, raw in enumerate(process.stdout):
        line = raw.decode(errors="replace")
        if line.startswith(REJECTED_LINE):
            folder.mkdir(exist_ok=True)
            (folder / f"{name}-{i}.json").write_text(line[len(REJECTED_LINE):].strip())


def write_params_file(exp: Any, config_file: Path, path: Path) -> Path:
    """A ROS 2 parameter file for the run's nodes (``node: ros__parameters: ...``)."""
    params: dict[str, Any] = {name: {"ros__parameters": {"config_file": str(config_file)}}
                              for name in ("world", "radio", "nest", "recorder")}
    for robot in range(exp.run.robots):
        params[f"robot_{robot}"] = {"ros__parameters": {"config_file": str(config_file), "robot_id": robot}}
    path.write_text(yaml.safe_dump(params, sort_keys=False))
    return path


def start(exp: Any, out: Path, bundles: dict[str, Bundle] | None = None) -> NodeSet:
    """Start the node set of a run whose folder (config.yaml) is ``out``; ``bundles``: what
    each remote host's processes get on their stdin (``ros.hosts``)."""
    from aita_allocators.algorithms import available

    config = (out / "config.yaml").resolve()
    params = write_params_file(exp, config, out / "ros_params.yaml")
    logs = out / "logs"
    logs.mkdir(exist_ok=True)
    nodes = NodeSet(config=config, ros_args=["--ros-args", "--params-file", str(params), "--log-level", "warn"],
                    log_dir=logs)
    nodes.launch("recorder", "recorder_node", "--bag", str((out / "bag").resolve()))
    # The nest runs in every run (the information centre is part of the system); only CAITA
    # robots call it, and the world waits for it only then.
    nodes.launch("nest", NEST_NODE)
    if available()[exp.run.allocator].broadcasts:
        nodes.launch("radio", "radio_node")
    # Robots scheduled to fail get a process of their own, so killing it kills only them.
    faults = exp.world.faults
    doomed = faults.fail_robots if faults.fail_at is not None else ()
    hosts: Hosts | None = exp.ros.hosts
    placed = {} if hosts is None else {r: host for host in hosts.hosts for r in hosts.placed()[host.name]}
    for ids in robot_processes(exp):
        name = f"robot_{ids[0]}" if ids[0] in doomed else f"robots_{ids[0]}-{ids[-1]}"
        host = placed.get(ids[0])
        if host is None:
            nodes.launch(name, "robot_node", "--robots", ",".join(str(r) for r in ids))
        else:
            assert bundles is not None
            nodes.launch_remote(name, host, ids, bundles[host.name])
    nodes.launch("world", "world_node")
    return nodes


def host_profiles(exp: Any, out: Path) -> dict[str, str]:
    """For a node set across hosts (``ros.hosts``): check this host's address, write every
    host's DDS profile to RUN/dds/HOST.xml, point this process (and so its children) at its
    own, and return the remote hosts' profiles by name. Nothing without ``ros.hosts``."""
    hosts: Hosts | None = exp.ros.hosts
    if hosts is None:
        return {}
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        try:
            probe.bind((hosts.here.address, 0))
        except OSError:
            raise UserError(f"ros.hosts.self.address: {hosts.here.address} is not an address of this host") from None
    folder = out / "dds"
    folder.mkdir(exist_ok=True)
    # Fast DDS probes this many participant ports per peer: every process of the run, the
    # inspection commands and a bridge fit.
    ports = len(robot_processes(exp)) + 16
    profiles = {}
    for name, address in [("self", hosts.here.address), *((h.name, h.address) for h in hosts.hosts)]:
        profiles[name] = dds.hosts_profile(address, hosts.addresses(), ports)
        (folder / f"{name}.xml").write_text(profiles[name])
    os.environ[dds.PROFILE_VARIABLE] = str((folder / "self.xml").resolve())
    return {name: text for name, text in profiles.items() if name != "self"}


def _fail(nodes: NodeSet, why: str) -> UserError:
    tails = []
    for name, log in nodes.logs.items():
        if log.exists() and log.stat().st_size:
            tails.append(f"--- {name}: " + log.read_text(errors="replace")[-600:].strip())
    return UserError(why + ("\n" + "\n".join(tails) if tails else ""))


@dataclass(frozen=True)
class FoxgloveAddress:
    """Where a live run is served to the Foxglove app (``aita run --foxglove PORT``)."""

    host: str
    port: int

    def check_free(self) -> None:
        """Raise :class:`UserError` unless the address can be listened on."""
        import socket

        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
            try:
                probe.bind((self.host, self.port))
            except OSError as error:
                raise UserError(f"--foxglove {self.port}: cannot listen on {self.host}:{self.port} "
                                f"({error.strerror})") from None


def run_ros(exp: Any, out: Path, progress: bool = True, timings: dict[str, float] | None = None,
            stop_request: StopRequest | None = None, foxglove: FoxgloveAddress | None = None) -> float:
    """Run the node set to the end condition; returns the wall time of the stepping. With
    ``timings``, also fills ``startup_s``: from the first process started to the first step.
    When ``stop_request`` gets a signal, every process is stopped (nothing respawned, the bag
    finalised) and :class:`Interrupted` is raised. With ``foxglove``, the run is served to the
    Foxglove app from its first step on (a bridge node started once the graph is complete, so
    it is never among the readers the world waits for)."""
    if foxglove is not None:
        foxglove.check_free()
    profiles = host_profiles(exp, Path(out))
    containment = dds.contain()
    (Path(out) / "ros_domain").write_text(f"{containment.domain_id}\n")
    print(f"ROS domain {containment.domain_id}: inspect the live run with 'aita node list --run {out}'",
          file=sys.stderr, flush=True)
    before = shm_files()
    started = time.perf_counter()
    # The run's key: its nodes seal what they send with it and hear nothing else; it lives
    # only as long as the run.
    key = create_run_key(Path(out))
    bundles = {name: Bundle(config=(Path(out) / "config.yaml").read_text(), key=key.read_bytes().hex(),
                            domain=containment.domain_id, profile=profile) for name, profile in profiles.items()}
    try:
        nodes = start(exp, Path(out), bundles)
    except BaseException:
        key.unlink(missing_ok=True)
        raise
    world = nodes.processes["world"]
    bar = RunProgress(exp, f"ros {exp.run.allocator} x{exp.run.robots}", enabled=progress)
    wall = None
    lines: queue.Queue[bytes | None] = queue.Queue()
    reached = [0]  # the world's last reported step (a disabled tqdm bar does not count)
    sampler = ResidentMemorySampler(nodes.processes, Path(out) / "logs" / "memory.csv", exp.ros.memory_sample_s,
                            step=lambda: reached[0]).start()

    def pump() -> None:
        assert world.stdout is not None
        for raw in world.stdout:
            lines.put(raw)
        lines.put(None)

    threading.Thread(target=pump, daemon=True).start()
    # The world prints a line every 100 steps; silence this long means the node set is stuck.
    stall_s = max(exp.ros.startup_timeout_s, 20 * exp.ros.step_timeout_s)
    try:
        deadline = time.monotonic() + exp.ros.startup_timeout_s
        stepping = False
        nest_down = False
        silent_since = time.monotonic()
        while True:
            if stop_request is not None and stop_request.signum is not None:
                break  # asked to stop: below, every process is stopped and nothing respawned
            if exp.ros.respawn_nest and not nest_down and nodes.processes["nest"].poll() is not None:
                print(f"nest died (exit code {nodes.processes['nest'].returncode}), respawning it", file=sys.stderr)
                nodes.respawn_nest()
            try:
                raw = lines.get(timeout=0.2)
            except queue.Empty:
                quiet = time.monotonic() - silent_since
                if stepping and quiet > stall_s:
                    raise _fail(nodes, f"the node set made no progress for {stall_s:.0f} s") from None
                if not stepping and time.monotonic() > deadline:
                    raise _fail(nodes, f"the node set did not come up within {exp.ros.startup_timeout_s} s") from None
                continue
            silent_since = time.monotonic()
            if raw is None:
                break
            event = control.parse_event(raw.decode(errors="replace").strip())
            if isinstance(event, control.GraphComplete):
                stepping = True
                if foxglove is not None:
                    nodes.launch("foxglove_bridge", "foxglove_bridge_node", "--host", foxglove.host,
                                 "--port", str(foxglove.port))
                    print(f"Foxglove: open a Foxglove WebSocket connection to ws://{foxglove.host}:{foxglove.port}",
                          file=sys.stderr, flush=True)
                if timings is not None:
                    timings["startup_s"] = time.perf_counter() - started
            elif isinstance(event, control.Progress):
                reached[0] = event.step
                bar.update(event.step, event.processed)
            elif isinstance(event, control.RobotsFailed):
                # faults.fail_at: the robots break down for real, their processes killed.
                for robot in event.robots:
                    process = nodes.processes.get(f"robot_{robot}")
                    if process is not None and process.poll() is None:
                        process.kill()
            elif isinstance(event, control.NestTransition) and event.event == "down":
                # faults.nest_down_at: the nest process dies for real; the world waits for this.
                nest = nodes.processes["nest"]
                nest.kill()
                nest.wait()
                nest_down = True
                nodes.tell_world(control.NEST_KILLED)
            elif isinstance(event, control.NestTransition):
                nodes.respawn_nest()
                nest_down = False
                nodes.tell_world(control.NEST_RESPAWNED)
            elif isinstance(event, control.Finished):
                wall = event.wall_s
                bar.update(event.step, event.processed)
        if stop_request is not None and stop_request.signum is not None:
            # Ctrl-C in a terminal reaches every process of the group: the world may be gone.
            raise Interrupted(stop_request.signum)
        code = world.wait()
        if code != 0 or wall is None:
            raise _fail(nodes, f"the world node stopped with exit code {code}")
        recorder = nodes.processes["recorder"]
        try:
            recorder.wait(timeout=60)
        except subprocess.TimeoutExpired:
            stop(recorder)
    finally:
        sampler.stop()
        bar.close()
        nodes.stop_all()
        key.unlink(missing_ok=True)
        clean_shm(before)
        del containment
    return wall if wall is not None else time.perf_counter() - started
