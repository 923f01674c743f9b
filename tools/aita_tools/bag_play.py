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


def _connections(folder: Path, topics: list[str] | None) -> dict[str, tuple[str, str]]:
    """Topic -> (type, message definition) of what the bag holds (only ``topics``, if given)."""
    from rosbags.highlevel import AnyReader

    with AnyReader([folder]) as reader:
        return {c.topic: (c.msgtype, c.msgdef.data)
                for c in reader.connections if not topics or c.topic in topics}


def _recorded(folder: Path, topics: list[str] | None) -> Iterator[tuple[str, str, int, bytes]]:
    from rosbags.highlevel import AnyReader

    with AnyReader([folder]) as reader:
        wanted = [c for c in reader.connections if not topics or c.topic in topics]
        for connection, stamp, raw in reader.messages(connections=wanted):
            yield connection.topic, connection.msgtype, stamp, bytes(raw)


def _profile(topic: str) -> Any:
    """The QoS the run offered on a topic (as the bag's metadata records it), keeping every
    sample of a reliable topic until its readers have it: at high rates a history of the run's
    depth was overwritten before delivery (at 50x half the messages were lost)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    from aita_allocators.graph import recorded_qos

    q = recorded_qos(topic)
    durability = DurabilityPolicy.TRANSIENT_LOCAL if q.transient_local else DurabilityPolicy.VOLATILE
    if not q.reliable:
        return QoSProfile(depth=q.depth, reliability=ReliabilityPolicy.BEST_EFFORT, durability=durability)
    if q.transient_local:  # a late reader gets the latest, as from the run
        return QoSProfile(depth=q.depth, reliability=ReliabilityPolicy.RELIABLE, durability=durability)
    return QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE, durability=durability)


def _wait_for_subscribers(node: Any, publishers: dict[str, Any], foxglove: Any, wanted: int,
                          wait_s: float) -> int:
    """Wait until ``wanted`` subscriptions have matched (ROS readers of any of the bag's
    topics, and Foxglove channel subscriptions), or, with ``wanted`` 0, until discovery has
    settled (the count unchanged for a second); never longer than ``wait_s``. Returns the count."""
    import rclpy

    def count() -> int:
        return sum(p.get_subscription_count() for p in publishers.values()) + (
            foxglove.subscriptions if foxglove is not None else 0)

    deadline = time.monotonic() + wait_s
    last, since = count(), time.monotonic()
    while time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
        now = count()
        if wanted and now >= wanted:
            return now
        if now != last:
            last, since = now, time.monotonic()
        elif not wanted and time.monotonic() - since >= 1.0:
            return now
    return count()


def bag_play(args: argparse.Namespace) -> int:
    """Republish a recorded run with /clock, at ``--rate`` times simulated time, to every
    subscriber that was waiting when it started (and to Foxglove with ``--foxglove``)."""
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
    connections = _connections(folder, args.topics)
    foxglove = None
    if getattr(args, "foxglove", None) is not None:
        from aita_tools.foxglove_server import FoxgloveServer

        try:
            foxglove = FoxgloveServer(port=args.foxglove, host=args.foxglove_host).start()
        except OSError as error:
            raise UserError(str(error)) from None
        for topic_name, (type_name, definition) in connections.items():
            foxglove.advertise(topic_name, type_name, definition)
        print(f"Foxglove: open a Foxglove WebSocket connection to {foxglove.address}", file=sys.stderr, flush=True)
    containment = dds.contain()
    import rclpy
    from rclpy.duration import Duration

    rclpy.init(args=[])
    node = rclpy.create_node("aita_bag_play")
    # Every publisher before the first message, so subscribers match before anything is sent.
    publishers = {topic_name: node.create_publisher(message_class(type_name), topic_name, _profile(topic_name))
                  for topic_name, (type_name, _) in connections.items()}
    matched = _wait_for_subscribers(node, publishers, foxglove, getattr(args, "wait_for", 0),
                                    getattr(args, "wait", 10.0))
    print(f"playing {folder} on ROS domain {containment.domain_id} at x{args.rate} to {matched} subscriptions",
          file=sys.stderr)
    sent = 0
    started_wall: float | None = None
    first_stamp = 0
    try:
        for topic_name, _type_name, stamp, raw in _recorded(folder, args.topics):
            if started_wall is None:
                started_wall, first_stamp = time.monotonic(), stamp
            due = started_wall + (stamp - first_stamp) / 1e9 / args.rate
            delay = due - time.monotonic()
            if delay > 0:
                time.sleep(delay)  # pacing the replay to simulated time, not synchronisation
            publishers[topic_name].publish(raw)
            if foxglove is not None:
                foxglove.log(topic_name, raw, stamp)
            sent += 1
            if args.limit and sent >= args.limit:
                break
    except KeyboardInterrupt:
        pass
    finally:
        # The readers have everything before we go (10 s at most in all: a reader may be gone).
        deadline = time.monotonic() + 10.0
        for publisher in publishers.values():
            publisher.wait_for_all_acked(Duration(seconds=max(0.0, deadline - time.monotonic())))
        node.destroy_node()
        rclpy.try_shutdown()
        if foxglove is not None:
            foxglove.stop()
        del containment
    print(f"published {sent} messages", file=sys.stderr)
    return 0
