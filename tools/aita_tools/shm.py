"""Fast DDS's shared-memory files in /dev/shm: which exist, which a process still holds
(from /proc), and removing the ones a killed run left behind (never another run's)."""
from __future__ import annotations

import os


def shm_files() -> set[str]:
    """The Fast DDS files in /dev/shm now."""
    try:
        return {f for f in os.listdir("/dev/shm") if "fastrtps" in f or "fastdds" in f}
    except OSError:
        return set()


def held_shm_files() -> set[str]:
    """/dev/shm files some process still has open or mapped."""
    held = set()
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            for line in open(f"/proc/{pid}/maps"):
                if "/dev/shm/" in line:
                    held.add(line.rsplit("/dev/shm/", 1)[1].strip())
            for fd in os.listdir(f"/proc/{pid}/fd"):
                target = os.readlink(f"/proc/{pid}/fd/{fd}")
                if target.startswith("/dev/shm/"):
                    held.add(target[len("/dev/shm/"):])
        except OSError:
            continue
    return held


def clean_shm(before: set[str]) -> list[str]:
    """Remove Fast DDS shared-memory files this run created that nobody holds any more
    (left behind when a process was killed)."""
    removed = []
    # Listed before the holders are looked for: a file another run creates while /proc is read
    # (its creator already holds it) is then no candidate, rather than unheld by the time seen.
    candidates = shm_files() - before
    held = held_shm_files()
    for name in sorted(candidates - held):
        try:
            os.unlink(f"/dev/shm/{name}")
            removed.append(name)
        except OSError:
            pass
    return removed
