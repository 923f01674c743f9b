"""The hypervisor's share of the machine, from /proc/stat."""
from __future__ import annotations

from aita_tools import host_steal

_STAT = """cpu  100 5 20 800 10 1 4 60 0 0
cpu0 50 2 10 400 5 0 2 30 0 0
intr 12345
"""


def test_the_aggregate_line_gives_busy_idle_and_steal() -> None:
    times = host_steal.parse(_STAT)
    assert times == host_steal.CpuTimes(busy=100 + 5 + 20 + 1 + 4, idle=800 + 10, steal=60)
    assert host_steal.parse("intr 1\n") is None


def test_the_share_is_the_stolen_part_of_all_time_between_two_readings() -> None:
    before = host_steal.CpuTimes(busy=100, idle=100, steal=0)
    after = host_steal.CpuTimes(busy=160, idle=120, steal=20)
    assert host_steal.steal_share(before, after) == 0.2
    assert host_steal.steal_share(before, before) is None  # no time passed
    assert host_steal.steal_share(None, after) is None


def test_this_machine_has_its_readings() -> None:
    first = host_steal.read()
    assert first is not None and first.busy + first.idle > 0
