"""How much of the machine's CPU time its hypervisor took while a benchmark ran (Linux's
``steal`` in /proc/stat). On a shared virtual machine the engines' speed swings with it (the
node set, which keeps both cores busy, most), so a bench row that names it can be judged."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

STAT = Path("/proc/stat")


@dataclass(frozen=True)
class CpuTimes:
    """The machine's CPU time so far, all cores, in clock ticks."""

    busy: int  # user, nice, system, irq, softirq
    idle: int  # idle, iowait
    steal: int  # taken by the hypervisor for other guests


def parse(text: str) -> CpuTimes | None:
    """The aggregate ``cpu`` line of a /proc/stat text (None without one)."""
    for line in text.splitlines():
        if line.startswith("cpu "):
            ticks = [int(v) for v in line.split()[1:9]]
            ticks += [0] * (8 - len(ticks))  # old kernels list fewer columns
            user, nice, system, idle, iowait, irq, softirq, steal = ticks
            return CpuTimes(busy=user + nice + system + irq + softirq, idle=idle + iowait, steal=steal)
    return None


def read() -> CpuTimes | None:
    """The machine's CPU times now (None where /proc/stat is not there)."""
    try:
        return parse(STAT.read_text())
    except OSError:
        return None


def steal_share(before: CpuTimes | None, after: CpuTimes | None) -> float | None:
    """The share of the machine's CPU time between two readings that the hypervisor took."""
    if before is None or after is None:
        return None
    total = (after.busy - before.busy) + (after.idle - before.idle) + (after.steal - before.steal)
    return round((after.steal - before.steal) / total, 3) if total > 0 else None
