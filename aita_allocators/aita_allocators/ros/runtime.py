"""Process plumbing shared by every node executable: DDS containment, an EventsExecutor, a
clean exit on SIGINT/SIGTERM (leaving the process's dropped-message counts in the run
folder), and the command line (``--config RUN/config.yaml``)."""
from __future__ import annotations

import argparse
import importlib
import signal
import sys
from collections.abc import Callable, Sequence
from typing import Any

from aita_allocators.ros import dds
from aita_allocators.ros.pinning import rejections_of, write_rejections
from aita_allocators.ros.seal import SealError


def spin_nodes(make_nodes: Callable[[], Sequence[Any]], args: Sequence[str] | None = None,
               on_exit: Callable[[Sequence[Any]], None] | None = None) -> int:
    """Contain DDS, init rclpy, build the nodes, spin them on one EventsExecutor until the
    process is told to stop (or a node calls ``rclpy.shutdown``); ``on_exit`` sees the nodes
    before they are destroyed. Exit code 0, or 2 when the run's key is missing."""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental.events_executor import EventsExecutor
    from rclpy.signals import SignalHandlerOptions

    containment = dds.contain()
    # SIGINT and SIGTERM only ask the loop to stop: raised inside a callback, a
    # KeyboardInterrupt could break off a half-written bag record, and a second signal (Ctrl-C
    # reaches the whole group, then the launcher asks again) the bag's finalisation.
    stop_requested: list[int] = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, _frame: stop_requested.append(signum))
    rclpy.init(args=list(sys.argv if args is None else args), signal_handler_options=SignalHandlerOptions.NO)
    nodes: Sequence[Any] = []
    try:
        nodes = make_nodes()
        executor = EventsExecutor()
        for node in nodes:
            executor.add_node(node)
        # Not executor.spin(): in this rclpy (Jazzy wheels) EventsExecutor.spin() busy-waits at
        # 100 % CPU as soon as a node has a timer; spin_once with a timeout sleeps properly.
        while rclpy.ok() and not stop_requested:
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except SealError as error:
        print(f"{(args or sys.argv)[0]}: error: {error}", file=sys.stderr)
        return 2
    finally:
        if on_exit is not None and nodes:
            on_exit(nodes)
        for node in nodes:
            closer = getattr(node, "close", None)
            if closer is not None:
                closer()
            node.destroy_node()
        rclpy.try_shutdown()
        del containment
    return 0


def node_main(name: str, description: str, make_nodes: Callable[[argparse.Namespace], Sequence[Any]],
              argv: Sequence[str] | None = None, extra: Sequence[tuple[str, str]] = ()) -> int:
    """The command line of a node process: ``--config RUN/config.yaml`` (plus ``extra``
    required options), then ROS arguments; builds the nodes and spins them."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--config", required=True, help="the run's resolved config.yaml")
    for flag, help_text in extra:
        parser.add_argument(flag, required=True, help=help_text)
    args, ros_args = parser.parse_known_args(list(sys.argv[1:] if argv is None else argv))
    return spin_nodes(lambda: make_nodes(args), [name, *ros_args],
                      on_exit=lambda nodes: write_rejections(args.config, name, rejections_of(nodes)))


def message_class(type_name: str) -> Any:
    """The Python class of a ROS type name, 'pkg/msg/Type' (or 'pkg/srv/Type')."""
    package, kind, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.{kind}"), name)
