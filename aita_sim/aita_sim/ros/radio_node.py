"""``radio``: the noise/range filter between the robots' broadcasts and what each receives.

It hears each robot process's statuses once per step (rows of a table, not N messages), and
when it has the step's broadcasts of every live robot it runs the same :class:`~aita_sim.radio.Medium` as
the in-process engine (loss, range from the world's true positions, one packet per
receiver) and publishes one RadioDelivery for the whole swarm (per receiver the index of the
broadcast it kept, or -1; each delivered broadcast once), plus the step's counts on
/radio/stats.
"""
from __future__ import annotations

import os
import sys
import time
from typing import Any

import numpy as np
from rclpy.node import Node

from aita_allocators import graph
from aita_allocators.core.random import CounterRandom
from aita_allocators.ros import qos, status_rows
from aita_allocators.ros.pinning import SealedPublisher, fix_parameters, subscribe_sealed
from aita_allocators.ros.runtime import node_main
from aita_allocators.ros.seal import load_run_key
from aita_allocators.ros.sensing_bytes import Sensing, SensingReader
from aita_allocators.ros.status_rows import MalformedRows, StatusTable
from aita_allocators.ros.validate import Rejections, rows_problem
from aita_msgs.msg import RadioDelivery, RadioReady, RadioStats, RobotStatuses, WorldSensing
from aita_sim import warm_up
from aita_sim.radio import Medium
from aita_sim.recording import messages
from aita_sim.ros.layout import robot_processes
from aita_sim.ros.parameters import declared_experiment


class RadioNode(Node):
    """Broadcasts in, one delivery out, one step at a time."""

    def __init__(self, config_file: str) -> None:
        super().__init__("radio")
        exp = declared_experiment(self, config_file)
        self.exp = exp
        self.n = exp.run.robots
        self.medium = Medium(exp.radio, CounterRandom(exp.run.seed))
        # Compiled before the radio can announce itself (the lock step times every step).
        warm_up.radio(exp)
        rows_problem(status_rows.empty(), self.n, 0)
        self.steps: dict[int, Sensing] = {}
        self.sensing_reader = SensingReader()
        # Per step: the live robots' rows heard so far, and who they are.
        self.statuses: dict[int, list[StatusTable]] = {}
        self.heard: dict[int, set[int]] = {}
        self.key = load_run_key(config_file)
        self.rejected = Rejections(self.get_logger())
        self.delivery_pub = SealedPublisher(self, RadioDelivery, graph.DELIVERY, qos.LOCKSTEP, self.key)
        self.delivery_writer = status_rows.RowsWriter(RadioDelivery)  # rclpy's message classes cost ~2x
        self.stats_pub = SealedPublisher(self, RadioStats, graph.RADIO_STATS, qos.COUNTERS, self.key)
        self.groups = len(robot_processes(exp))
        # Raw: the rows are read from the bytes (rclpy's message classes cost ~6x as much).
        self.rows_reader = status_rows.RowsReader(RobotStatuses)
        subscribe_sealed(self, RobotStatuses, graph.STATUSES, self._on_statuses, qos.LOCKSTEP, self.key,
                         self.rejected, raw=True)
        self.step_sub: Any = None
        self.first_seen: dict[int, float] = {}
        self.delivered_up_to = -1
        self._timer = self.create_timer(0.05, self._tick)
        fix_parameters(self, self.rejected)

    def _tick(self) -> None:
        if self.step_sub is None:
            # Listen to the world only once the recorder hears our counts and every robot group
            # our deliveries (the world counts our subscription before it starts).
            heard = self.stats_pub.get_subscription_count() >= 1
            if heard and self.delivery_pub.get_subscription_count() >= self.groups:
                self.step_sub = subscribe_sealed(self, WorldSensing, graph.SENSING, self._on_step, qos.LOCKSTEP,
                                                 self.key, self.rejected, raw=True)
                # The world waits for this before its first step (the counts above only pace
                # the start: what a reader matched late missed comes from the writers' history).
                ready_pub = SealedPublisher(self, RadioReady, graph.RADIO_READY, qos.LATCHED, self.key)
                announcement = RadioReady(step=0, pid=os.getpid())
                ready_pub.publish(announcement)
                # Again every second: a flood on the topic must not hide the radio for good.
                self.create_timer(1.0, lambda: ready_pub.publish(announcement))
            return
        now = time.perf_counter()
        for step, since in list(self.first_seen.items()):
            if now - since > self.exp.ros.step_timeout_s and step in self.steps:
                self._deliver(step, timed_out=True)

    def _on_step(self, data: bytes) -> None:
        msg = self.sensing_reader.checked(data, self.n)
        if isinstance(msg, str):
            self.rejected.drop(graph.SENSING, msg)
            return
        if msg.step <= self.delivered_up_to:
            # The world sends a step again (a slow robot, a nest coming back): delivered once.
            return
        self.steps[int(msg.step)] = msg
        self.first_seen.setdefault(int(msg.step), time.perf_counter())
        self._try(int(msg.step))

    def _on_statuses(self, data: bytes) -> None:
        try:
            leaves, rows = self.rows_reader.read(data)
        except MalformedRows as error:
            self.rejected.drop(graph.STATUSES, str(error))
            return
        step = int(leaves["step"][0])
        problem = rows_problem(rows, self.n, step)
        if problem is not None:
            self.rejected.drop(graph.STATUSES, problem)
            return
        # A robot out of the arena answers the world, but does not broadcast. Such rows may come
        # after the step's delivery (a robot the fault schedule broke answers its last step while
        # the world moves on without it): they carry nothing for the radio, so nothing is late.
        if not rows.live.all():
            rows = status_rows.take(rows, np.flatnonzero(rows.live))
        if len(rows) and step <= self.delivered_up_to:
            self.rejected.drop(graph.STATUSES, f"step {step} already delivered")
            return
        if len(rows):
            self.statuses.setdefault(step, []).append(rows)
            self.heard.setdefault(step, set()).update(rows.robot_id.tolist())
            self.first_seen.setdefault(step, time.perf_counter())
        self._try(step)

    def _try(self, step: int) -> None:
        world = self.steps.get(step)
        if world is None:
            return
        heard = self.heard.get(step, set())
        if all(int(i) in heard for i in np.flatnonzero(np.asarray(world.live, bool))):
            self._deliver(step)

    def _deliver(self, step: int, timed_out: bool = False) -> None:
        world = self.steps.pop(step)
        self.delivered_up_to = max(self.delivered_up_to, step)
        heard = self.heard.pop(step, set())
        rows = status_rows.concat(self.statuses.pop(step, []))
        self.first_seen.pop(step, None)
        live = np.asarray(world.live, bool)
        # One row per sender, in robot order (a status sent twice counts once): usually so already.
        if len(rows) and not (np.diff(rows.robot_id) > 0).all():
            _, first = np.unique(rows.robot_id, return_index=True)
            rows = status_rows.take(rows, first)
        if not live[rows.robot_id].all():
            rows = status_rows.take(rows, np.flatnonzero(live[rows.robot_id]))
        senders = rows.robot_id
        positions = np.stack([np.asarray(world.x), np.asarray(world.y)], axis=1)
        listening = live.copy()
        if timed_out:
            listening[[i for i in np.flatnonzero(live) if i not in heard]] = False
        delivery = self.medium.broadcast(step, senders, positions, listening)
        # Each delivered broadcast once; every receiver points at the one it kept.
        chosen = np.asarray(delivery.packet, np.int64)
        kept = np.unique(chosen[chosen >= 0])
        # index[row] = position of sender row ``row`` in the message; the extra last slot stays
        # -1, so the receivers that got nothing (row -1) map to -1.
        index = np.full(senders.shape[0] + 1, -1, np.int16)
        index[kept] = np.arange(len(kept), dtype=np.int16)
        # Every broadcast kept by someone (usual at 40 robots in range): the rows as they are.
        sent = rows if len(kept) == len(rows) else status_rows.take(rows, kept)
        self.delivery_pub.publish_bytes(self.delivery_writer.write(sent, step=step + 1, packet=index[chosen]))
        self.stats_pub.publish(messages.radio_stats(step, delivery.counts))


def main(argv: list[str] | None = None) -> int:
    """Run the radio node."""
    return node_main("radio", "The radio node.", lambda args: [RadioNode(args.config)], argv)

if __name__ == "__main__":
    sys.exit(main())
