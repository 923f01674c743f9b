"""DDS containment: the environment it sets, domains per run, and a live node's sockets."""
from __future__ import annotations

import ipaddress
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from aita_allocators.ros import dds


def test_contain_sets_localhost_discovery_and_the_profile() -> None:
    env: dict[str, str] = {}
    result = dds.contain(env)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert Path(env["FASTRTPS_DEFAULT_PROFILES_FILE"]).is_file()
    assert int(env["ROS_DOMAIN_ID"]) == result.domain_id
    assert result.localhost_only


def test_profile_disables_builtin_transports_and_whitelists_loopback() -> None:
    text = dds.PROFILE_FILE.read_text()
    assert "<useBuiltinTransports>false</useBuiltinTransports>" in text
    assert "<address>127.0.0.1</address>" in text and "<type>SHM</type>" in text
    assert "<nanosec>500000000</nanosec>" in text  # announcements every 0.5 s


def test_a_domain_set_by_the_user_is_kept() -> None:
    env = {"ROS_DOMAIN_ID": "77"}
    assert dds.contain(env).domain_id == 77


def test_concurrent_runs_get_distinct_domains() -> None:
    first, second = dds.contain({}), dds.contain({})
    assert first.domain_id != second.domain_id
    first.claim.close()  # type: ignore[union-attr]
    second.claim.close()  # type: ignore[union-attr]


def test_a_node_set_across_hosts_takes_the_launchers_profile_and_no_other_peers() -> None:
    env = {dds.PROFILE_VARIABLE: "/run/x/dds/self.xml", "ROS_DOMAIN_ID": "5", "ROS_STATIC_PEERS": "192.168.1.9"}
    result = dds.contain(env)
    assert not result.localhost_only and result.profile == Path("/run/x/dds/self.xml")
    assert env["FASTDDS_DEFAULT_PROFILES_FILE"] == env["FASTRTPS_DEFAULT_PROFILES_FILE"] == "/run/x/dds/self.xml"
    # The middleware applies the profile as it is; the user's static peers are not added.
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SYSTEM_DEFAULT" and "ROS_STATIC_PEERS" not in env


def test_a_hosts_profile_names_the_hosts_addresses_and_nothing_else() -> None:
    import xml.etree.ElementTree as ET

    text = dds.hosts_profile("10.0.0.1", ["10.0.0.1", "10.0.0.2"], 24)
    root = ET.fromstring(text)
    addresses = {e.text for e in root.iter() if e.tag.endswith("address")}
    assert addresses == {"10.0.0.1", "10.0.0.2"}
    tags = {e.tag.split("}")[1] for e in root.iter()}
    # No builtin transports (they would bind every interface), no multicast locators.
    assert "<useBuiltinTransports>false</useBuiltinTransports>" in text
    assert not any("ulticast" in tag for tag in tags)
    unicast = [e for e in root.iter() if e.tag.endswith("metatrafficUnicastLocatorList")]
    assert [a.text for a in unicast[0].iter() if a.tag.endswith("address")] == ["10.0.0.1"]
    whitelist = [e for e in root.iter() if e.tag.endswith("interfaceWhiteList")]
    assert [a.text for a in whitelist[0]] == ["10.0.0.1"]
    assert "<maxInitialPeersRange>24</maxInitialPeersRange>" in text


def _transports(text: str) -> dict[str, dict[str, list[str]]]:
    """Per transport descriptor of a profile: its children's texts by tag."""
    import xml.etree.ElementTree as ET

    out: dict[str, dict[str, list[str]]] = {}
    for descriptor in ET.fromstring(text).iter():
        if descriptor.tag.endswith("}transport_descriptor"):
            fields: dict[str, list[str]] = {}
            for child in descriptor.iter():
                fields.setdefault(child.tag.split("}")[1], []).append((child.text or "").strip())
            out[fields["transport_id"][0]] = fields
    return out


def test_a_replacement_process_gets_the_loopback_profile_without_shared_memory() -> None:
    env = {"ROS_DOMAIN_ID": "5", dds.UDP_ONLY_VARIABLE: "1"}
    result = dds.contain(env)
    text = Path(env["FASTRTPS_DEFAULT_PROFILES_FILE"]).read_text()
    assert result.profile == Path(env["FASTDDS_DEFAULT_PROFILES_FILE"]) and result.localhost_only
    # rmw's LOCALHOST range would add shared memory again: the profile is taken as it is.
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SYSTEM_DEFAULT"
    transports = _transports(text)
    assert list(transports) == ["aita_udp_loopback"]
    assert transports["aita_udp_loopback"]["address"] == ["127.0.0.1"]
    assert transports["aita_udp_loopback"]["maxInitialPeersRange"] == [str(dds.LOCALHOST_PEERS_RANGE)]
    assert "aita_shm" not in text and "<type>SHM</type>" not in text
    # Everything else of the loopback profile stays: no builtin transports, discovery on 127.0.0.1.
    assert "<useBuiltinTransports>false</useBuiltinTransports>" in text
    assert text.count("<address>127.0.0.1</address>") == dds.PROFILE_FILE.read_text().count(
        "<address>127.0.0.1</address>")


def test_a_replacement_process_across_hosts_keeps_its_hosts_profile_but_shared_memory(tmp_path: Path) -> None:
    hosts = tmp_path / "self.xml"
    hosts.write_text(dds.hosts_profile("10.0.0.1", ["10.0.0.1", "10.0.0.2"], 24))
    env = {"ROS_DOMAIN_ID": "5", dds.PROFILE_VARIABLE: str(hosts), dds.UDP_ONLY_VARIABLE: "1"}
    result = dds.contain(env)
    text = Path(env["FASTRTPS_DEFAULT_PROFILES_FILE"]).read_text()
    assert not result.localhost_only and env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SYSTEM_DEFAULT"
    transports = _transports(text)
    assert list(transports) == ["aita_udp_hosts"]
    assert transports["aita_udp_hosts"]["maxInitialPeersRange"] == ["24"]  # the hosts' own, not replaced
    assert transports["aita_udp_hosts"]["address"] == ["10.0.0.1"]


NODE = textwrap.dedent("""
    import sys, time
    import rclpy
    from std_msgs.msg import String
    rclpy.init()
    node = rclpy.create_node("containment_probe")
    pub = node.create_publisher(String, "probe", 10)
    heard = []
    sub = node.create_subscription(String, "probe", heard.append, 10)
    end = time.monotonic() + float(sys.argv[1])
    ready = False
    while time.monotonic() < end:
        pub.publish(String(data="x"))
        rclpy.spin_once(node, timeout_sec=0.1)
        if heard and not ready:  # its own sample back: every transport it uses is open
            print("ready", flush=True)
            ready = True
    rclpy.shutdown()
""")


def _socket_inodes(pid: int) -> set[str]:
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    return inodes


def _udp_bindings(pid: int) -> list[tuple[str, int]]:
    """(address, port) of every IPv4 UDP socket the process holds, from /proc/net/udp."""
    inodes = _socket_inodes(pid)
    bound = []
    for line in Path(f"/proc/{pid}/net/udp").read_text().splitlines()[1:]:
        fields = line.split()
        if fields[9] in inodes:
            hex_addr, hex_port = fields[1].split(":")
            address = str(ipaddress.IPv4Address(bytes.fromhex(hex_addr)[::-1]))
            bound.append((address, int(hex_port, 16)))
    return bound


def test_a_running_node_listens_on_loopback_only() -> None:
    """Every DDS locator (the domain's well-known ports) is bound to 127.0.0.1.

    Fast DDS also opens ephemeral send-only sockets on 0.0.0.0 and the external address;
    nothing is ever sent from them, which the strace test below checks.
    """
    domain = int(os.environ["ROS_DOMAIN_ID"])
    process = subprocess.Popen([sys.executable, "-c", NODE, "3"], stdout=subprocess.PIPE, text=True)
    try:
        assert process.stdout is not None and process.stdout.readline().strip() == "ready"
        bindings = _udp_bindings(process.pid)
    finally:
        process.wait(timeout=30)
    base = 7400 + 250 * domain  # RTPS port mapping: PB + DG * domain
    locators = [(a, p) for a, p in bindings if base <= p < base + 250]
    assert locators, bindings
    assert all(address == "127.0.0.1" for address, _ in locators), bindings
    assert not [(a, p) for a, p in bindings if a not in ("127.0.0.1", "0.0.0.0") and base <= p < base + 250]


def test_a_replacement_node_maps_no_shared_memory_and_binds_loopback_only() -> None:
    """What a respawned nest gets: no Fast DDS file in /dev/shm mapped or open, and every UDP
    socket (the ephemeral send sockets too) on 127.0.0.1."""
    probe = textwrap.dedent("""
        import os, sys
        from aita_allocators.ros import dds
        os.environ[dds.UDP_ONLY_VARIABLE] = "1"
        dds.contain()
        import rclpy
        from std_msgs.msg import String
        rclpy.init()
        node = rclpy.create_node("replacement_probe")
        pub = node.create_publisher(String, "probe", 10)
        heard = []
        sub = node.create_subscription(String, "probe", heard.append, 10)
        while not heard:  # its own sample back: the transports are in use
            pub.publish(String(data="x"))
            rclpy.spin_once(node, timeout_sec=0.1)
        print("ready", flush=True)
        sys.stdin.readline()
        rclpy.shutdown()
    """)
    process = subprocess.Popen([sys.executable, "-c", probe], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                               text=True)
    try:
        assert process.stdout is not None and process.stdout.readline().strip() == "ready"
        maps = Path(f"/proc/{process.pid}/maps").read_text()
        opened = [os.readlink(fd) for fd in Path(f"/proc/{process.pid}/fd").iterdir()]
        bindings = _udp_bindings(process.pid)
    finally:
        assert process.stdin is not None
        process.stdin.close()
        process.wait(timeout=30)
    assert "/dev/shm/fastrtps" not in maps and "/dev/shm/fastdds" not in maps
    assert not [target for target in opened if target.startswith("/dev/shm/")]
    assert bindings and {address for address, _ in bindings} == {"127.0.0.1"}, bindings


@pytest.mark.skipif(shutil.which("strace") is None, reason="strace is not installed")
def test_every_packet_a_node_sends_goes_to_loopback(tmp_path: Path) -> None:
    log = tmp_path / "strace.log"
    subprocess.run(["strace", "-f", "-qq", "-e", "trace=sendto,sendmsg,sendmmsg", "-o", str(log),
                    sys.executable, "-c", NODE, "2"], check=True, capture_output=True, timeout=60)
    sends = [line for line in log.read_text().splitlines() if "sin_addr=inet_addr(" in line]
    assert sends, "the probe node sent no UDP packets at all"
    destinations = {line.split('sin_addr=inet_addr("')[1].split('"')[0] for line in sends}
    assert destinations <= {"127.0.0.1"}, destinations
