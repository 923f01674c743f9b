"""One node set across hosts (`aita run --hosts`): two network namespaces joined by a veth pair
stand for this host and host b, b with a /dev/shm of its own, so nothing but DDS over the
veth crosses. The test makes them and removes them; nothing else on any network is touched."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

FRESH_ENV = {k: v for k, v in os.environ.items() if k != "ROS_DOMAIN_ID"}


def aita(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "aita_tools.cli", *args], capture_output=True, text=True,
                          timeout=timeout, env=FRESH_ENV)


@dataclass(frozen=True)
class TwoHosts:
    """Namespace names and addresses of this host (a) and host b."""

    a: str
    b: str
    address_a: str
    address_b: str

    def run_on_a(self, *command: str) -> list[str]:
        return ["ip", "netns", "exec", self.a, *command]


def _ip(*args: str) -> None:
    subprocess.run(["ip", *args], check=True, capture_output=True, timeout=10)


@pytest.fixture
def two_hosts() -> Iterator[TwoHosts]:
    if os.geteuid() != 0 or shutil.which("ip") is None or shutil.which("unshare") is None:
        pytest.skip("needs root, ip and unshare to make network namespaces")
    tag = f"{os.getpid() % 100000}"
    hosts = TwoHosts(a=f"aita{tag}a", b=f"aita{tag}b", address_a=f"10.213.{os.getpid() % 250}.1",
                     address_b=f"10.213.{os.getpid() % 250}.2")
    try:
        _ip("netns", "add", hosts.a)
        _ip("netns", "add", hosts.b)
        _ip("link", "add", f"av{tag}a", "type", "veth", "peer", "name", f"av{tag}b")
        for ns, end, address in ((hosts.a, "a", hosts.address_a), (hosts.b, "b", hosts.address_b)):
            _ip("link", "set", f"av{tag}{end}", "netns", ns)
            _ip("-n", ns, "addr", "add", f"{address}/30", "dev", f"av{tag}{end}")
            _ip("-n", ns, "link", "set", f"av{tag}{end}", "up")
            _ip("-n", ns, "link", "set", "lo", "up")
    except subprocess.CalledProcessError as error:
        for ns in (hosts.a, hosts.b):
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)
        pytest.skip(f"cannot make network namespaces here: {error.stderr.decode().strip()}")
    yield hosts
    # Deleting a namespace deletes the veth end in it, and so the pair.
    for ns in (hosts.a, hosts.b):
        subprocess.run(["ip", "netns", "del", ns], capture_output=True, timeout=10)


def hosts_file(hosts: TwoHosts, folder: Path, robots: str) -> tuple[Path, Path]:
    """The hosts file the README shows, with a wrapper as b's launch prefix (ssh in the field):
    it enters b's namespace with a private /dev/shm and notes which network namespace ran."""
    marker = folder / "b-netns.txt"
    wrapper = folder / "on-b.sh"
    wrapper.write_text(f"""#!/bin/sh
exec ip netns exec {hosts.b} unshare -m sh -c \\
  'mount -t tmpfs aita-shm /dev/shm && readlink /proc/self/ns/net >> {marker} && exec "$@"' sh "$@"
""")
    wrapper.chmod(0o755)
    path = folder / "hosts.yaml"
    path.write_text(yaml.safe_dump({"self": {"address": hosts.address_a},
                                    "hosts": [{"name": "b", "address": hosts.address_b, "launch": [str(wrapper)],
                                               "robots": robots}]}))
    return path, marker


def netns_inode(name: str) -> str:
    return f"net:[{os.stat(f'/run/netns/{name}').st_ino}]"


@pytest.mark.parametrize("allocator,extra", [
    ("daita", []),
    # The nest's service across the veth, and a robot of host b killed by the fault schedule.
    ("caita", ["--set", "faults.fail_at=150", "--set", "faults.fail_robots=[7]"]),
])
def test_a_node_set_across_two_hosts_equals_the_in_process_run(two_hosts: TwoHosts, tmp_path: Path,
                                                               allocator: str, extra: list[str]) -> None:
    hosts, marker = hosts_file(two_hosts, tmp_path, "5-9")
    args = ["--robots", "10", "--steps", "400", "--allocator", allocator, "--set", "run.target_processed=null",
            "--set", "ros.min_robots_per_process=1", "--quiet", "--no-figures", *extra]
    out = tmp_path / "ros"
    launcher = subprocess.Popen(two_hosts.run_on_a(sys.executable, "-m", "aita_tools.cli", "run", "--engine", "ros",
                                                   *args, "--hosts", str(hosts), "--out", str(out)),
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=FRESH_ENV)
    try:
        # While it runs, the inspection command finds host b's robot nodes through the run's
        # own DDS profile (it runs on this host, as a user would).
        deadline, nodes = time.monotonic() + 60, []
        while launcher.poll() is None and time.monotonic() < deadline and "/robot_9" not in nodes:
            if (out / "ros_domain").is_file():
                listed = subprocess.run(two_hosts.run_on_a(sys.executable, "-m", "aita_tools.cli", "node", "list",
                                                           "--run", str(out)), capture_output=True, text=True,
                                        timeout=60, env=FRESH_ENV)
                nodes = listed.stdout.split()
            else:
                time.sleep(0.1)  # polling for the launcher's domain file, not synchronisation
        stdout, stderr = launcher.communicate(timeout=240)
    finally:
        if launcher.poll() is None:
            launcher.kill()
            launcher.wait()
    assert launcher.returncode == 0, stderr[-3000:]
    ran = json.loads(stdout)
    inproc = aita("run", "--engine", "inproc", *args, "--out", str(tmp_path / "inproc"))
    assert inproc.returncode == 0, inproc.stderr
    expected = json.loads(inproc.stdout)
    for key in set(expected) - {"engine", "wall_s"}:
        assert ran[key] == expected[key], (key, ran[key], expected[key])
    assert ran["rejected"] == {}
    # Host b's robots ran in b's namespace (ros.robot_processes_per_host: two processes, and
    # robot 7 alone in a third when the fault schedule kills it), and their counts came back
    # to the run folder.
    assert set(marker.read_text().split()) == {netns_inode(two_hosts.b)}
    assert len(marker.read_text().split()) == (3 if extra else 2)
    assert list((out / "rejected").glob("b-robot*.json"))
    assert "/robot_9" in nodes, nodes
    # Every process is gone from both hosts; the run key too.
    for ns in (two_hosts.a, two_hosts.b):
        assert subprocess.run(["ip", "netns", "pids", ns], capture_output=True, text=True).stdout.split() == []
    assert not (out / "run.key").exists()
    profile = (out / "dds" / "b.xml").read_text()
    assert two_hosts.address_b in profile and "127.0.0.1" not in profile


def test_a_hosts_file_mistake_is_one_line_naming_the_key(tmp_path: Path) -> None:
    def run_with(hosts: dict) -> str:
        path = tmp_path / "hosts.yaml"
        path.write_text(yaml.safe_dump(hosts))
        result = aita("run", "--robots", "10", "--steps", "10", "--hosts", str(path), "--out", str(tmp_path / "r"))
        assert result.returncode == 2 and len(result.stderr.strip().splitlines()) == 1, result.stderr
        return result.stderr

    good = {"name": "b", "address": "10.9.0.2", "launch": ["ssh", "b"], "robots": "5-9"}
    assert "hosts[0].robots: robot 10 is not in the run (robots 0-9)" in run_with(
        {"self": {"address": "10.9.0.1"}, "hosts": [{**good, "robots": "5-12"}]})
    assert "hosts[1].robots: robot 6 is placed on b already" in run_with(
        {"self": {"address": "10.9.0.1"}, "hosts": [good, {**good, "name": "c", "address": "10.9.0.3",
                                                           "robots": "6"}]})
    assert "self.address: 0.0.0.0 must be the host's own unicast address" in run_with(
        {"self": {"address": "0.0.0.0"}, "hosts": [good]})
    assert "hosts[0].address: 'b.local' is not an IPv4 address" in run_with(
        {"self": {"address": "10.9.0.1"}, "hosts": [{**good, "address": "b.local"}]})
    assert "hosts[0].launch: must name a command" in run_with(
        {"self": {"address": "10.9.0.1"}, "hosts": [{**good, "launch": []}]})
    # An address this host does not have is caught before any process starts.
    assert "ros.hosts.self.address: 10.9.0.1 is not an address of this host" in run_with(
        {"self": {"address": "10.9.0.1"}, "hosts": [good]})
    assert not (tmp_path / "r" / "logs").exists()
    result = aita("run", "--engine", "inproc", "--hosts", str(tmp_path / "hosts.yaml"))
    assert result.returncode == 2 and "use it with --engine ros" in result.stderr
