"""Process plumbing shared by every node executable: DDS containment, the experiment from
the run's config file, an EventsExecutor, and a clean exit on SIGINT/SIGTERM."""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Any, Callable, Sequence

from aita_tools import dds


def load_experiment_file(path: str | Path) -> Any:
    """The validated experiment of a run folder's resolved config file."""
    import yaml

    from aita_sim.config import experiment_from_mapping

    return experiment_from_mapping(yaml.safe_load(Path(path).read_text()))


def spin_nodes(make_nodes: Callable[[], Sequence[Any]], args: Sequence[str] | None = None) -> int:
    """Contain DDS, init rclpy, build the nodes, spin them on one EventsExecutor until the
    process is told to stop (or a node calls ``rclpy.shutdown``); exit code 0."""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental.events_executor import EventsExecutor

    containment = dds.contain()
    rclpy.init(args=list(sys.argv if args is None else args))
    nodes: Sequence[Any] = []
    try:
        nodes = make_nodes()
        executor = EventsExecutor()
        for node in nodes:
            executor.add_node(node)
        # Not executor.spin(): in this rclpy (Jazzy wheels) EventsExecutor.spin() busy-waits at
        # 100 % CPU as soon as a node has a timer; spin_once with a timeout sleeps properly.
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in nodes:
            closer = getattr(node, "close", None)
            if closer is not None:
                closer()
            node.destroy_node()
        rclpy.try_shutdown()
        del containment
    return 0
