"""Keep DDS on this host: loopback-only discovery and transports, and one ROS domain per run.

Every entry point that may start a ROS 2 participant calls :func:`contain` before
``rclpy.init()``. Child processes inherit the environment it sets, so a launcher calls it
once and all its nodes share the run's domain. ``AITA_MULTI_HOST=1`` switches containment
off for users who really run a swarm across several hosts.
"""
from __future__ import annotations

import fcntl
import os
import tempfile
from collections.abc import MutableMapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

PROFILE_FILE = Path(__file__).with_name("fastdds_localhost.xml")
MULTI_HOST_VARIABLE = "AITA_MULTI_HOST"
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
    if env.get(MULTI_HOST_VARIABLE, "") == "1":
        return Containment(domain_id=domain, localhost_only=False, profile=None, claim=claim)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(PROFILE_FILE)
    env["FASTDDS_DEFAULT_PROFILES_FILE"] = str(PROFILE_FILE)
    env.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    return Containment(domain_id=domain, localhost_only=True, profile=PROFILE_FILE, claim=claim)
