"""``aita node``, ``aita topic`` and ``aita bag info``: the project's own ``ros2`` CLI equivalents
for inspecting a run (replaying one is :mod:`aita_tools.bag_play`, salvaging a cut bag
:mod:`aita_tools.bag_recover`).

The ``ros2`` command cannot be installed from PyPI; these use rclpy's graph API with the same
names and output shapes. Inspect a live run on its domain: ``aita node list --domain N``
(the launcher prints N and writes it to RUN/ros_domain).
"""
from __future__ import annotations

import argparse
import os
import time
from pathlib import Path
from typing import Any

from aita_allocators.ros import dds
from aita_tools.errors import UserError


def add_domain_argument(parser: argparse.ArgumentParser) -> None:
    """--domain / --run: which ROS domain to look at."""
    parser.add_argument("--domain", type=int, help="ROS domain of the run (default: $ROS_DOMAIN_ID)")
    parser.add_argument("--run", help="a run folder: use the domain its launcher recorded")


def use_domain(args: argparse.Namespace) -> None:
    """Point this process at the run's ROS domain (from --domain, --run or the environment)."""
    if getattr(args, "run", None):
        marker = Path(args.run) / "ros_domain"
        if not marker.is_file():
            raise UserError(f"{args.run}: no ros_domain file (was it run with --engine ros?)")
        os.environ["ROS_DOMAIN_ID"] = marker.read_text().strip()
        profile = Path(args.run) / "dds" / "self.xml"
        if profile.is_file():  # a node set across hosts: DDS reaches its hosts, not loopback
            os.environ[dds.PROFILE_VARIABLE] = str(profile.resolve())
    elif getattr(args, "domain", None) is not None:
        os.environ["ROS_DOMAIN_ID"] = str(args.domain)
    elif not os.environ.get("ROS_DOMAIN_ID"):
        raise UserError("say which run to inspect: --domain N, --run RUN_FOLDER or ROS_DOMAIN_ID=N")


class _Graph:
    """A short-lived node that waits for discovery, then answers graph questions."""

    def __init__(self, args: argparse.Namespace, settle_s: float = 1.5) -> None:
        use_domain(args)
        self.containment = dds.contain()
        import rclpy

        self.rclpy = rclpy
        rclpy.init(args=[])
        self.node = rclpy.create_node(f"aita_inspect_{os.getpid()}")
        end = time.monotonic() + settle_s  # participants announce every 0.5 s
        while time.monotonic() < end:
            rclpy.spin_once(self.node, timeout_sec=0.1)

    def __enter__(self) -> _Graph:
        return self

    def __exit__(self, *exc: object) -> None:
        self.node.destroy_node()
        self.rclpy.try_shutdown()


def message_class(type_name: str) -> Any:
    """The Python class of 'pkg/msg/Type', or a clear error when it is not installed."""
    from aita_allocators.ros.runtime import message_class as lookup

    try:
        return lookup(type_name)
    except (ImportError, AttributeError, ValueError):
        raise UserError(f"message type {type_name} is not installed here") from None


def _to_plain(value: Any) -> Any:
    if hasattr(value, "get_fields_and_field_types"):
        return {name: _to_plain(getattr(value, name)) for name in value.get_fields_and_field_types()}
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, (list, tuple)):
        return [_to_plain(v) for v in value]
    return value


def message_to_yaml(msg: Any) -> str:
    """A message as YAML, like ``ros2 topic echo``."""
    import yaml

    return yaml.safe_dump(_to_plain(msg), sort_keys=False, default_flow_style=None, width=120)


def node_list(args: argparse.Namespace) -> int:
    """Print every node of the graph, one fully qualified name per line."""
    with _Graph(args) as g:
        own = g.node.get_name()
        names = sorted(f"{ns.rstrip('/')}/{name}" for name, ns in g.node.get_node_names_and_namespaces()
                       if name != own)
    print("\n".join(names))
    return 0


def _topic_type(g: _Graph, name: str, wait_s: float) -> str:
    """The topic's type, once discovery shows it (a publisher can take a moment to be
    discovered)."""
    end = time.monotonic() + wait_s
    while True:
        for topic, types in g.node.get_topic_names_and_types():
            if topic == name:
                return types[0]
        if time.monotonic() >= end:
            raise UserError(f"topic {name} is not on the graph (waited {wait_s:g} s)")
        g.rclpy.spin_once(g.node, timeout_sec=0.1)


def topic(args: argparse.Namespace) -> int:
    """aita topic list | info NAME | echo NAME | hz NAME."""
    if args.action != "list" and not args.name:
        raise UserError(f"'aita topic {args.action}' needs a topic name")
    with _Graph(args) as g:
        if args.action == "list":
            for name, types in sorted(g.node.get_topic_names_and_types()):
                print(f"{name} [{', '.join(types)}]" if args.show_types else name)
            return 0
        type_name = _topic_type(g, args.name, args.wait)
        if args.action == "info":
            print(f"Type: {type_name}")
            print(f"Publisher count: {g.node.count_publishers(args.name)}")
            print(f"Subscription count: {g.node.count_subscribers(args.name)}")
            for kind, infos in (("Publisher", g.node.get_publishers_info_by_topic(args.name)),
                                ("Subscription", g.node.get_subscriptions_info_by_topic(args.name))):
                for info in infos:
                    reliability = info.qos_profile.reliability.name
                    print(f"  {kind}: {info.node_namespace.rstrip('/')}/{info.node_name} ({reliability})")
            return 0
        cls = message_class(type_name)
        from rclpy.qos import QoSProfile, ReliabilityPolicy

        received: list[float] = []

        def on_message(msg: Any) -> None:
            received.append(time.monotonic())
            if args.action == "echo":
                print(message_to_yaml(msg) + "---", flush=True)

        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.BEST_EFFORT)
        g.node.create_subscription(cls, args.name, on_message, qos)
        # The window opens with the first message: the publisher must discover this reader
        # first (and /clock is sent only while somebody listens).
        first_by = time.monotonic() + args.wait
        while not received and time.monotonic() < first_by:
            g.rclpy.spin_once(g.node, timeout_sec=0.1)
        end = time.monotonic() + args.duration
        while received and time.monotonic() < end and (args.action != "echo" or len(received) < args.count):
            g.rclpy.spin_once(g.node, timeout_sec=0.1)
        if args.action == "hz":
            if len(received) < 2:
                print(f"no messages on {args.name} in {args.wait:g} s" if not received else
                      f"one message on {args.name} in {args.duration:g} s")
                return 1
            span = received[-1] - received[0]
            print(f"average rate: {(len(received) - 1) / span:.3f} Hz over {len(received)} messages")
    return 0


def bag_folder(path: str) -> Path:
    """The rosbag2 folder of a bag or run folder (a clear error when there is none)."""
    folder = Path(path)
    if (folder / "bag" / "metadata.yaml").is_file():
        folder = folder / "bag"
    if not (folder / "metadata.yaml").is_file():
        raise UserError(f"{path}: not a rosbag2 folder (no metadata.yaml)")
    return folder


def bag_info(args: argparse.Namespace) -> int:
    """Like ``ros2 bag info``: files, duration, and message count per topic."""
    from rosbags.highlevel import AnyReader

    folder = bag_folder(args.bag)
    try:
        with AnyReader([folder]) as reader:
            files = sorted(p.name for p in folder.glob("*.mcap"))
            duration = (reader.end_time - reader.start_time) / 1e9 if reader.message_count else 0.0
            size = sum((folder / f).stat().st_size for f in files)
            print(f"Files:             {', '.join(files)}")
            print(f"Bag size:          {size / 1e6:.1f} MB")
            print("Storage id:        mcap")
            print(f"Duration:          {duration:.3f} s (simulated)")
            print(f"Messages:          {reader.message_count}")
            print("Topic information:")
            for c in sorted(reader.connections, key=lambda c: c.topic):
                print(f"  Topic: {c.topic} | Type: {c.msgtype} | Count: {c.msgcount} | Serialization Format: cdr")
    except (UserError, BrokenPipeError):
        raise
    except Exception as error:  # noqa: BLE001 - any rosbags/mcap failure means an unreadable bag
        raise UserError(f"{folder}: cannot read the bag ({type(error).__name__}: {error})") from None
    return 0
