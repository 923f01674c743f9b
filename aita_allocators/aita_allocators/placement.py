"""Where a run's processes live: ``ros.hosts`` (``aita run --hosts HOSTS.yaml``) places robot
processes on other hosts; the world, the radio, the nest, the recorder and every robot not
placed elsewhere stay on this host. Every node reads the placement from the run's config, so
the world and the radio count the same robot processes the launcher starts.

    self: {address: 10.0.0.1}
    hosts:
      - {name: b, address: 10.0.0.2, launch: ["ssh", "robot-b"], robots: "5-9"}
"""
from __future__ import annotations

import ipaddress
from collections.abc import Sequence
from dataclasses import dataclass, field

from aita_allocators.core.typed_config import ConfigError, require, sub


def parse_robots(text: str, key: str) -> tuple[int, ...]:
    """``"5-9,12"`` -> (5, 6, 7, 8, 9, 12); raises :class:`ConfigError` naming ``key``."""
    robots: list[int] = []
    for part in text.split(","):
        first, dash, last = part.strip().partition("-")
        try:
            lo, hi = int(first), int(last if dash else first)
        except ValueError:
            raise ConfigError(key, f"{text!r} is not a list of robots and ranges (\"5-9\", \"0,3,7-8\")") from None
        require(0 <= lo <= hi, key, f"range {part.strip()!r} must run from low to high, from 0")
        robots.extend(range(lo, hi + 1))
    require(len(set(robots)) == len(robots), key, f"{text!r} names a robot twice")
    return tuple(robots)


def _ipv4(address: str, key: str) -> None:
    try:
        ip = ipaddress.IPv4Address(address)
    except ValueError:
        raise ConfigError(key, f"{address!r} is not an IPv4 address") from None
    # DDS is configured for these addresses only: a wildcard or a multicast group would open
    # it to the whole network, loopback would reach no other host.
    require(not (ip.is_unspecified or ip.is_multicast or ip.is_loopback), key,
            f"{address} must be the host's own unicast address on the network between the hosts")


@dataclass(frozen=True)
class LocalHost:
    """This host: the launcher's, where the world, radio, nest and recorder run."""

    address: str

    def validate(self, prefix: str) -> None:
        _ipv4(self.address, sub(prefix, "address"))


@dataclass(frozen=True)
class RemoteHost:
    """A host that runs some robot processes."""

    name: str
    address: str
    # Any command that runs a command on that host (["ssh", "user@b"]); the launcher appends
    # the remote group's command to it.
    launch: tuple[str, ...]
    # The robots it runs: "5-9", "0,3,7-8".
    robots: str
    # The folder of the project's node executables on that host (null: the same folder as here,
    # as on hosts that share one installation path).
    bin: str | None = None

    def validate(self, prefix: str) -> None:
        require(self.name.replace("-", "").replace("_", "").isalnum(), sub(prefix, "name"),
                f"{self.name!r}: letters, digits, '-' and '_' only (it names the host's log files)")
        _ipv4(self.address, sub(prefix, "address"))
        require(len(self.launch) >= 1, sub(prefix, "launch"), "must name a command (['ssh', 'user@b'])")
        parse_robots(self.robots, sub(prefix, "robots"))


@dataclass(frozen=True)
class Hosts:
    """The hosts of one node set (``ros.hosts``)."""

    here: LocalHost = field(metadata={"key": "self"})
    hosts: tuple[RemoteHost, ...]

    def validate(self, prefix: str) -> None:
        require(len(self.hosts) >= 1, sub(prefix, "hosts"), "must list at least one other host")
        names, addresses = set(), {self.here.address}
        for i, host in enumerate(self.hosts):
            key = f"{sub(prefix, 'hosts')}[{i}]"
            require(host.name not in names, f"{key}.name", f"{host.name!r} is listed twice")
            require(host.address not in addresses, f"{key}.address", f"{host.address} is listed twice")
            names.add(host.name)
            addresses.add(host.address)
        seen: dict[int, str] = {}
        for i, host in enumerate(self.hosts):
            for robot in parse_robots(host.robots, f"{sub(prefix, 'hosts')}[{i}].robots"):
                require(robot not in seen, f"{sub(prefix, 'hosts')}[{i}].robots",
                        f"robot {robot} is placed on {seen.get(robot)} already")
                seen[robot] = host.name

    def check_robots(self, robots: int, prefix: str) -> None:
        """Raise :class:`ConfigError` when a host names a robot the run does not have."""
        for i, host in enumerate(self.hosts):
            key = f"{sub(prefix, 'hosts')}[{i}].robots"
            beyond = [r for r in parse_robots(host.robots, key) if r >= robots]
            require(not beyond, key, f"robot {beyond[0] if beyond else 0} is not in the run (robots 0-{robots - 1})")

    def placed(self) -> dict[str, tuple[int, ...]]:
        """Each remote host's robots, by host name."""
        return {host.name: parse_robots(host.robots, host.name) for host in self.hosts}

    def addresses(self) -> list[str]:
        """Every host's address, this host's first."""
        return [self.here.address, *(host.address for host in self.hosts)]


def remote_robots(hosts: Hosts | None) -> Sequence[tuple[int, ...]]:
    """The robots of each remote host (none without ``ros.hosts``)."""
    return [] if hosts is None else list(hosts.placed().values())
