"""Robot placement across hosts: the robots a hosts file names, and the processes they get."""
from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from aita_allocators.core.typed_config import ConfigError, build
from aita_allocators.graph import robot_groups
from aita_allocators.placement import Hosts, parse_robots


def test_robot_lists_and_ranges() -> None:
    assert parse_robots("5-9", "k") == (5, 6, 7, 8, 9)
    assert parse_robots("0, 3,7-8", "k") == (0, 3, 7, 8)
    for bad, why in (("9-5", "low to high"), ("a-b", "not a list"), ("1,1", "twice"), ("", "not a list")):
        with pytest.raises(ConfigError, match=why):
            parse_robots(bad, "k")


def test_the_yaml_key_self_is_this_host() -> None:
    hosts = build(Hosts, {"self": {"address": "10.0.0.1"},
                          "hosts": [{"name": "b", "address": "10.0.0.2", "launch": ["ssh", "b"], "robots": "2-3"}]},
                  "ros.hosts")
    assert hosts.here.address == "10.0.0.1" and hosts.placed() == {"b": (2, 3)}
    assert hosts.addresses() == ["10.0.0.1", "10.0.0.2"]


@given(robots=st.integers(1, 40), processes=st.integers(1, 8), at_least=st.integers(1, 12), data=st.data())
def test_every_robot_is_in_one_process_and_no_process_spans_two_hosts(robots: int, processes: int, at_least: int,
                                                                      data: st.DataObject) -> None:
    ids = list(range(robots))
    shuffled = data.draw(st.permutations(ids))
    cut = sorted(data.draw(st.lists(st.integers(0, robots), max_size=3)))
    parts = [shuffled[a:b] for a, b in zip([0, *cut], [*cut, robots])]
    remote = [p for p in parts[1:] if p]
    alone = tuple(data.draw(st.lists(st.sampled_from(ids), max_size=3, unique=True)))
    groups = robot_groups(robots, processes, alone, remote, at_least)
    assert sorted(r for g in groups for r in g) == ids
    host_of = {r: i + 1 for i, host in enumerate(remote) for r in host}
    shared: dict[int, list[int]] = {}
    for group in groups:
        hosts = {host_of.get(r, 0) for r in group}
        assert len(hosts) == 1
        assert not (set(group) & set(alone)) or len(group) == 1
        if not set(group) & set(alone):
            shared.setdefault(hosts.pop(), []).append(len(group))
    # Each host's other robots: over as many processes as asked, evenly, fewer when the host has
    # fewer than ``at_least`` robots per process (one at least).
    for host, sizes in shared.items():
        members = [r for r in ids if host_of.get(r, 0) == host and r not in alone]
        assert len(sizes) == max(min(processes, len(members) // at_least), 1) and max(sizes) - min(sizes) <= 1
        assert len(sizes) == 1 or min(sizes) >= at_least
