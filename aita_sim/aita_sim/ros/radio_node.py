"""``radio``: the noise/range filter between the robots' broadcasts and their inboxes.

It hears each robot's status once per step (N messages, not N squared), and when it has the
step's broadcasts of every live robot it runs the same :class:`~aita_sim.radio.Medium` as
the in-process engine (loss, range from the world's true positions, one packet per
receiver) and publishes one RadioPacket to every robot's inbox (``delivered`` false when
nothing got through), plus the step's counts on /radio/stats.
"""
from __future__ import annotations

import sys
import time
from typing import Any

import numpy as np
from rclpy.node import Node

from aita_allocators import graph
from aita_allocators.core.random import CounterRandom
from aita_allocators.ros import qos
from aita_allocators.ros.runtime import node_main
from aita_allocators.ros.validate import Rejections, status_problem
from aita_msgs.msg import RadioPacket, RadioStats, RobotStatus, WorldStep
from aita_sim.config import load_experiment_file
from aita_sim.radio import Medium
from aita_sim.recording import messages


class RadioNode(Node):
    """Broadcasts in, inboxes out, one step at a time."""

    def __init__(self, config_file: str) -> None:
        super().__init__("radio")
        self.declare_parameter("config_file", config_file)
        exp = load_experiment_file(str(self.get_parameter("config_file").value))
        self.exp = exp
        self.n = exp.run.robots
        self.medium = Medium(exp.radio, CounterRandom(exp.run.seed))
        self.steps: dict[int, WorldStep] = {}
        self.statuses: dict[int, dict[int, RobotStatus]] = {}
        self.inbox_pubs = [self.create_publisher(RadioPacket, graph.inbox_topic(i), qos.STATE) for i in range(self.n)]
        self.stats_pub = self.create_publisher(RadioStats, graph.RADIO_STATS, qos.COUNTERS)
        for i in range(self.n):
            self.create_subscription(RobotStatus, graph.status_topic(i), self._on_status, qos.COUNTERS)
        self.step_sub: Any = None
        self.first_seen: dict[int, float] = {}
        self.rejected = Rejections(self.get_logger())
        self.delivered_up_to = -1
        self._timer = self.create_timer(0.05, self._tick)

    def _tick(self) -> None:
        if self.step_sub is None:
            # Listen to the world only once the recorder hears our counts and every robot its inbox.
            if self.stats_pub.get_subscription_count() >= 1 and all(
                    p.get_subscription_count() >= 1 for p in self.inbox_pubs):
                self.step_sub = self.create_subscription(WorldStep, graph.WORLD_STEP, self._on_step, qos.COUNTERS)
            return
        now = time.perf_counter()
        for step, since in list(self.first_seen.items()):
            if now - since > self.exp.ros.step_timeout_s and step in self.steps:
                self._deliver(step, timed_out=True)

    def _on_step(self, msg: WorldStep) -> None:
        self.steps[int(msg.step)] = msg
        self.first_seen.setdefault(int(msg.step), time.perf_counter())
        self._try(int(msg.step))

    def _on_status(self, msg: RobotStatus) -> None:
        problem = status_problem(msg, self.n)
        if problem is None and msg.step <= self.delivered_up_to:
            problem = f"step {msg.step} already delivered"
        if problem is not None:
            self.rejected.drop("status", problem)
            return
        step = int(msg.step)
        self.statuses.setdefault(step, {})[int(msg.robot_id)] = msg
        self.first_seen.setdefault(step, time.perf_counter())
        self._try(step)

    def _try(self, step: int) -> None:
        world = self.steps.get(step)
        if world is None:
            return
        live = np.asarray(world.live, bool)
        heard = self.statuses.get(step, {})
        if all(int(i) in heard for i in np.flatnonzero(live)):
            self._deliver(step)

    def _deliver(self, step: int, timed_out: bool = False) -> None:
        world = self.steps.pop(step)
        self.delivered_up_to = max(self.delivered_up_to, step)
        heard = self.statuses.pop(step, {})
        self.first_seen.pop(step, None)
        live = np.asarray(world.live, bool)
        senders = np.array(sorted(i for i in heard if live[i]), np.int64)
        positions = np.stack([np.asarray(world.x), np.asarray(world.y)], axis=1)
        listening = live.copy()
        if timed_out:
            listening[[i for i in np.flatnonzero(live) if i not in heard]] = False
        delivery = self.medium.broadcast(step, senders, positions, listening)
        for receiver in range(self.n):
            row = int(delivery.packet[receiver])
            packet = RadioPacket(step=step + 1, receiver_id=receiver, delivered=row >= 0)
            if row >= 0:
                packet.status = heard[int(senders[row])]
            self.inbox_pubs[receiver].publish(packet)
        self.stats_pub.publish(messages.radio_stats(step, delivery.counts))


def main(argv: list[str] | None = None) -> int:
    """Run the radio node."""
    return node_main("radio", "The radio node.", lambda args: [RadioNode(args.config)], argv)

if __name__ == "__main__":
    sys.exit(main())
