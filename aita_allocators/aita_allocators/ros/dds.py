"""Keep DDS on this host: loopback-only discovery and transports, and one ROS domain per run.

Every entry point that may start a ROS 2 participant calls :func:`contain` before
``rclpy.init()``. Child processes inherit the environment it sets, so a launcher calls it
once and all its nodes share the run's domain.

A node set across hosts (``aita run --hosts``) is the one exception: the launcher writes each
host a profile (:func:`hosts_profile`) that opens DDS to the named hosts' addresses and no
other (unicast discovery to those peers only, no multicast, transports bound to the host's own
address), and points ``AITA_DDS_PROFILE`` at it.
"""
from __future__ import annotations

import fcntl
import hashlib
import os
import tempfile
import xml.etree.ElementTree as ElementTree
from collections.abc import MutableMapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

PROFILE_FILE = Path(__file__).with_name("fastdds_localhost.xml")
_PROFILES_NAMESPACE = "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"
PROFILE_VARIABLE = "AITA_DDS_PROFILE"
# Set (to 1) for a process that replaces one killed on this host: it gets its profile without
# shared memory (:func:`without_shared_memory`).
UDP_ONLY_VARIABLE = "AITA_DDS_UDP_ONLY"
_DERIVED_DIR = Path(tempfile.gettempdir()) / "aita-dds-profiles"
# The participants one host's UDP discovery probes for under rmw_fastrtps's LOCALHOST range.
LOCALHOST_PEERS_RANGE = 32
# Fast DDS maps a domain to UDP ports; ids above 232 overflow the port range.
DOMAIN_RANGE = range(1, 233)
_LOCK_DIR = Path(tempfile.gettempdir()) / "aita-ros-domains"


@dataclass(frozen=True)
class Containment:
    """What :func:`contain` decided, for logs and tests."""

    domain_id: int
    localhost_only: bool
    profile: Path | None
    # The open lock file of a domain this process claimed: the claim lasts while it is open,
    # so keep this object alive for the whole run.
    claim: TextIO | None = field(default=None, compare=False, repr=False)


def _claim_free_domain() -> tuple[int, TextIO]:
    """Claim a domain id no other live AITA run on this host holds (advisory file locks)."""
    _LOCK_DIR.mkdir(parents=True, exist_ok=True)
    start = os.getpid() % len(DOMAIN_RANGE)
    ids = list(DOMAIN_RANGE)
    for domain in ids[start:] + ids[:start]:
        handle = open(_LOCK_DIR / f"{domain}.lock", "a+")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            continue
        return domain, handle
    raise RuntimeError(f"every ROS domain in {DOMAIN_RANGE} is held by another AITA run")


def contain(env: MutableMapping[str, str] | None = None) -> Containment:
    """Set the environment so DDS stays on loopback and this run gets its own ROS domain.

    A ``ROS_DOMAIN_ID`` already set (by the user, or by the launcher that started this
    process) is kept; otherwise a free one is claimed for the lifetime of this process.
    """
    env = os.environ if env is None else env
    claim = None
    if env.get("ROS_DOMAIN_ID", "").strip() == "":
        domain, claim = _claim_free_domain()
        env["ROS_DOMAIN_ID"] = str(domain)
    domain = int(env["ROS_DOMAIN_ID"])
    # Peers come from the profile only, never from the user's environment.
    env.pop("ROS_STATIC_PEERS", None)
    hosts = env.get(PROFILE_VARIABLE, "").strip()
    profile = Path(hosts) if hosts else PROFILE_FILE
    udp_only = env.get(UDP_ONLY_VARIABLE, "").strip() == "1"
    if udp_only:
        # rmw_fastrtps's LOCALHOST range adds a shared-memory transport of its own to any
        # profile: this process takes its profile as it is, which already keeps DDS on loopback
        # (no builtin transports, UDP and discovery on 127.0.0.1), with rmw's peer range.
        profile = _udp_only(profile, None if hosts else LOCALHOST_PEERS_RANGE)
    # The middleware takes a hosts profile as it is (no ROS discovery range on top of it).
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "SYSTEM_DEFAULT" if hosts or udp_only else "LOCALHOST"
    env["FASTRTPS_DEFAULT_PROFILES_FILE"] = env["FASTDDS_DEFAULT_PROFILES_FILE"] = str(profile)
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    return Containment(domain_id=domain, localhost_only=not hosts, profile=profile, claim=claim)


def _udp_only(profile: Path, peers_range: int | None) -> Path:
    """A file holding ``profile`` without shared memory, named by its content (so processes
    deriving the same profile at once write the same file), written whole or not at all."""
    text = without_shared_memory(profile.read_text(), peers_range)
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    _DERIVED_DIR.mkdir(parents=True, exist_ok=True)
    path = _DERIVED_DIR / f"{profile.stem}-udp-{digest}.xml"
    if not path.exists():
        scratch = path.with_suffix(f".{os.getpid()}.tmp")
        scratch.write_text(text)
        scratch.replace(path)
    return path


def _locator(address: str, indent: str) -> str:
    return f"{indent}<locator><udpv4><address>{address}</address></udpv4></locator>"


def hosts_profile(own: str, hosts: Sequence[str], max_processes: int) -> str:
    """The Fast DDS profile of one host of a node set across hosts: UDP on ``own`` address
    only, discovery unicast to ``hosts`` (every host's address, this one's included) and to
    nobody else, no multicast; shared memory between this host's own processes. Each host is
    probed for ``max_processes`` participants (Fast DDS's initial-peer port range)."""
    peers = "\n".join(_locator(address, " " * 12) for address in hosts)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<!-- A node set across hosts, as seen from {own}: DDS reaches the named hosts only. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>aita_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>aita_udp_hosts</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>{max_processes}</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>{own}</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="aita_hosts" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>aita_shm</transport_id>
          <transport_id>aita_udp_hosts</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
{_locator(own, " " * 12)}
          </metatrafficUnicastLocatorList>
          <initialPeersList>
{peers}
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
"""


def without_shared_memory(profile: str, peers_range: int | None = None) -> str:
    """The Fast DDS profile ``profile`` (XML text) with its shared-memory transports taken out:
    the participant talks over its UDP transports only. ``peers_range`` sets the UDP
    transports' ``maxInitialPeersRange`` where the profile leaves it to Fast DDS.

    For a process that replaces one killed on this host (the respawned nest). Fast DDS 2.14
    gives the newcomer the dead process's shared-memory port, and when that port fails its
    health check it is removed and created anew while the live writers may keep the old segment
    mapped and push into it, heard by nobody. A UDP port is a socket, which the kernel frees with
    the dead process.
    """
    ElementTree.register_namespace("", _PROFILES_NAMESPACE)
    root = ElementTree.fromstring(profile)
    ns = {"p": _PROFILES_NAMESPACE}
    shared: set[str] = set()
    for descriptors in root.iterfind(".//p:transport_descriptors", ns):
        for descriptor in list(descriptors):
            kind = descriptor.find("p:type", ns)
            if kind is None:
                continue
            if (kind.text or "").strip() == "SHM":
                shared.add((descriptor.findtext("p:transport_id", "", ns) or "").strip())
                descriptors.remove(descriptor)
            elif (kind.text or "").strip() == "UDPv4" and peers_range is not None \
                    and descriptor.find("p:maxInitialPeersRange", ns) is None:
                # Placed where the hosts profile has it, right after the type.
                element = ElementTree.Element(f"{{{_PROFILES_NAMESPACE}}}maxInitialPeersRange")
                element.text, element.tail = str(peers_range), kind.tail
                descriptor.insert(list(descriptor).index(kind) + 1, element)
    for transports in root.iterfind(".//p:userTransports", ns):
        for transport in list(transports):
            if (transport.text or "").strip() in shared:
                transports.remove(transport)
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<!-- Written by aita_allocators.ros.dds.without_shared_memory: '
            'the profile of the run, UDP only. -->\n' + ElementTree.tostring(root, encoding="unicode") + "\n")
