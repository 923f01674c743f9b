"""``aita bag play``: republish a recorded run with its /clock (like ``ros2 bag play``)."""
from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from aita_allocators.ros import dds
from aita_tools.errors import UserError
from aita_tools.inspect_commands import bag_folder, message_class, use_domain


def _recorded(folder: Path, topics: list[str] | None) -> Iterator[tuple[str, str, int, bytes]]:
    from rosbags.highlevel import AnyReader

    with AnyReader([folder]) as reader:
        wanted = [c for c in reader.connections if not topics or c.topic in topics]
        for connection, stamp, raw in reader.messages(connections=wanted):
            yield connection.topic, connection.msgtype, stamp, bytes(raw)


def bag_play(args: argparse.Namespace) -> int:
    """Republish a recorded run with /clock, at ``--rate`` times simulated time."""
    from aita_sim.recording.bag import BAG_FORMAT, bag_format

    folder = bag_folder(args.bag)
    if args.rate <= 0:
        raise UserError("--rate must be > 0")
    recorded = bag_format(folder)
    if recorded != BAG_FORMAT:
        # Replay publishes the recorded bytes as today's message types: an older layout would
        # be misread by every subscriber. Metrics and figures decode old bags from their schemas.
        raise UserError(f"{folder}: recorded in bag format {recorded}, this version replays format {BAG_FORMAT} "
                        f"(aita metrics and aita plot still read it)")
    if not os.environ.get("ROS_DOMAIN_ID") and args.domain is None and not args.run:
        args.domain = None  # contain() claims a fresh domain; it is printed below
    elif args.run or args.domain is not None:
        use_domain(args)
    containment = dds.contain()
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    rclpy.init(args=[])
    node = rclpy.create_node("aita_bag_play")
    publishers: dict[str, Any] = {}
    print(f"playing {folder} on ROS domain {containment.domain_id} at x{args.rate}", file=sys.stderr)
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    sent = 0
    started_wall: float | None = None
    first_stamp = 0
    try:
        for topic_name, type_name, stamp, raw in _recorded(folder, args.topics):
            if topic_name not in publishers:
                publishers[topic_name] = node.create_publisher(message_class(type_name), topic_name, qos)
            if started_wall is None:
                started_wall, first_stamp = time.monotonic(), stamp
            due = started_wall + (stamp - first_stamp) / 1e9 / args.rate
            delay = due - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            publishers[topic_name].publish(raw)
            sent += 1
            if args.limit and sent >= args.limit:
                break
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        del containment
    print(f"published {sent} messages", file=sys.stderr)
    return 0
