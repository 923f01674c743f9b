"""The robot processes of a run: which robots each one hosts, on which host. The launcher
starts them; the radio counts them before it listens."""
from __future__ import annotations

from typing import Any

from aita_allocators import graph
from aita_allocators.placement import remote_robots


def robot_processes(exp: Any) -> list[list[int]]:
    """Every robot process's robots: robots the fault schedule kills alone, the others of each
    host spread over ``ros.robot_processes_per_host`` processes of at least
    ``ros.min_robots_per_process`` robots each (one process if the host has fewer), no process
    spanning two hosts (``ros.hosts``)."""
    faults = exp.world.faults
    return graph.robot_groups(exp.run.robots, exp.ros.robot_processes_per_host,
                              faults.fail_robots if faults.fail_at is not None else (),
                              remote_robots(exp.ros.hosts), exp.ros.min_robots_per_process)
