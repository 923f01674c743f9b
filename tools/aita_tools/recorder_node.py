"""``recorder``: subscribes raw to the run's topics and writes the rosbag2 MCAP folder.

Only the run's sealed messages are heard (:mod:`aita_allocators.ros.pinning`). They are
written as they arrive, as CDR bytes with the seal zeroed (no deserialisation), stamped
with the simulated time of the step they carry; /clock is written with each step's
demand/supply and the viewers' topics beside each snapshot, never taken from the network
(they carry no seal). Robot statuses are kept at the status decimation: the
robot processes' RobotStatuses of those steps are opened and each live robot's row goes to
its own /robot_<i>/status as a RobotStatus, as the in-process engine writes it.
The bag is finalised on SIGINT/SIGTERM, or by itself once the world has announced its last
step and that step's demand/supply and snapshot are in.

The recorder announces itself on /recorder/ready once each of its readers has matched every
publisher of its topic, and the world takes its first step only then: a volatile reader
that matches a writer after a sample went out never gets that sample, so without the
announcement the first step's demand/supply could be missing from the bag.
"""
from __future__ import annotations

import collections
import os
import struct
import sys
from pathlib import Path
from typing import Any

import numpy as np
from rclpy.node import Node

from aita_allocators import graph
from aita_allocators.algorithms import uses_nest
from aita_allocators.ros import qos, status_rows
from aita_allocators.ros.pinning import SealedPublisher, fix_parameters, subscribe_sealed
from aita_allocators.ros.runtime import message_class, node_main
from aita_allocators.ros.seal import load_run_key
from aita_allocators.ros.status_rows import MalformedRows
from aita_allocators.ros.validate import Rejections, rows_problem, snapshot_problem
from aita_sim.recording.bag import BagWriter
from aita_sim.recording.cdr import Serializer
from aita_sim.ros import viewers
from aita_sim.ros.layout import robot_processes
from aita_sim.ros.parameters import declared_experiment
from aita_sim.world.arena import Arena

_STEP = struct.Struct("<I")  # `step` is the first field of every aita_msgs message recorded


def step_of(data: bytes) -> int:
    """The `step` field of a serialised aita_msgs message (after the 4-byte CDR header)."""
    return _STEP.unpack_from(data, 4)[0]


class RecorderNode(Node):
    """Writes every message of the run's topics to the bag."""

    def __init__(self, config_file: str, bag: str) -> None:
        super().__init__("recorder")
        self.declare_parameter("bag", bag)
        exp = declared_experiment(self, config_file)
        self.dt = exp.run.dt
        self.dt_ns = int(round(exp.run.dt * 1e9))
        self.scene = viewers.Scene(exp.world.robot.radius, Arena.from_params(exp.world.arena))
        self.status_every = exp.record.status_every
        self.cdr = Serializer()
        topics = graph.recorded_topics(exp.run.robots, uses_nest(exp.run.allocator))
        from aita_allocators.algorithms import available

        # What must be in before the bag can close: the world's last step, and the radio's
        # counts of the step before it when there is a radio.
        self.final_topics = [(graph.DEMAND_SUPPLY, 0), (graph.SNAPSHOT, 0)]
        if available()[exp.run.allocator].broadcasts:
            self.final_topics.append((graph.RADIO_STATS, -1))
        self.closing: Any = None
        self.statuses_cls = message_class(graph.STATUSES_TYPE)
        self.rows_reader = status_rows.RowsReader(self.statuses_cls)
        self.roster = exp.run.robots
        self.duplicate_window = exp.ros.duplicate_window
        self.rejected = Rejections(self.get_logger())
        # Per once-per-step topic, the steps recorded lately: a duplicate arrives soon after
        # its original, so a short window catches it and memory stays bounded.
        self.seen: dict[str, collections.deque[int]] = {}
        self.writer = BagWriter(Path(str(self.get_parameter("bag").value)), topics).__enter__()
        self.final_step: int | None = None
        self.latest: dict[str, int] = {}
        self.closed = False
        key = load_run_key(config_file)
        # Only the run's sealed topics are heard; /clock and the viewers' topics, which carry
        # no seal, are written from them (each step's clock with its demand/supply).
        # Per subscription, the publishers it must have matched before the first step.
        self.publishers_wanted: list[tuple[Any, int]] = []
        for topic, type_name in topics.items():
            if type_name != graph.STATUS_TYPE and topic not in graph.FROM_SNAPSHOT and topic != graph.CLOCK:
                subscription = subscribe_sealed(self, message_class(type_name), topic,
                                                self._callback(topic, type_name), qos.RECORDER, key, self.rejected,
                                                raw=True)
                # The world's topics; the nest's view; the counts of the nest and the radio.
                wanted = 1 + int(available()[exp.run.allocator].broadcasts) if topic == graph.RADIO_STATS else 1
                self.publishers_wanted.append((subscription, wanted))
        subscription = subscribe_sealed(self, self.statuses_cls, graph.STATUSES, self._on_statuses, qos.RECORDER, key,
                                        self.rejected, raw=True)
        self.publishers_wanted.append((subscription, len(robot_processes(exp))))
        from aita_msgs.msg import RecorderReady, WorldStep

        subscribe_sealed(self, WorldStep, graph.FINISHED, self._on_finished, qos.LATCHED_READER, key, self.rejected)
        self.ready_pub = SealedPublisher(self, RecorderReady, graph.RECORDER_READY, qos.LATCHED, key)
        self.ready_msg = RecorderReady(step=0, pid=os.getpid())
        self._ready_timer = self.create_timer(0.05, self._check_ready)
        fix_parameters(self, self.rejected)

    def _check_ready(self) -> None:
        """Announce the recorder once every reader has matched its publishers, then again
        every second (a flood on /recorder/ready must not hide it for good)."""
        if all(sub.get_publisher_count() >= wanted for sub, wanted in self.publishers_wanted):
            self._ready_timer.cancel()
            self._announce()
            self.create_timer(1.0, self._announce)

    def _announce(self) -> None:
        self.ready_pub.publish(self.ready_msg)

    def _callback(self, topic: str, type_name: str) -> Any:
        once = type_name in (graph.DEMAND_SUPPLY_TYPE, graph.SNAPSHOT_TYPE)
        snapshot_cls = message_class(type_name) if type_name == graph.SNAPSHOT_TYPE else None

        def write(data: bytes) -> None:
            if self.closed:
                return
            if snapshot_cls is None:
                if self._write(topic, step_of(data), data, once) and topic == graph.DEMAND_SUPPLY:
                    self._write_clock(step_of(data))
                return
            # Figures and metrics read snapshots whole: a malformed one is not recorded.
            from rclpy.serialization import deserialize_message

            try:
                snapshot = deserialize_message(data, snapshot_cls)
                problem = snapshot_problem(snapshot, self.roster)
            except Exception:  # noqa: BLE001 - malformed CDR
                problem = "malformed CDR"
            if problem is not None:
                self.rejected.drop(topic, problem)
                return
            if self._write(topic, step_of(data), data, once):
                self._write_viewers(snapshot)

        return write

    def _write(self, topic: str, step: int, data: bytes | memoryview, once: bool) -> bool:
        """Write one message (``once``: unless this step's is in already); whether it was."""
        if once:
            recent = self.seen.setdefault(topic, collections.deque(maxlen=self.duplicate_window))
            if step in recent:
                self.rejected.drop(topic, f"second message for step {step}")
                return False
            recent.append(step)
        self.writer.write(topic, step * self.dt_ns, data)
        self.latest[topic] = max(step, self.latest.get(topic, -1))
        if self.final_step is not None:
            self._maybe_close()
        return True

    def _write_clock(self, step: int) -> None:
        """The step's /clock, as the world publishes it beside each demand/supply."""
        self.writer.write(graph.CLOCK, step * self.dt_ns, self.cdr.clock(step, self.dt))

    def _write_viewers(self, snapshot: Any) -> None:
        """Beside each snapshot, the viewers' poses and markers built from it (a replay in
        Foxglove or RViz shows the arena; the in-process recorder writes the same)."""
        from rclpy.serialization import serialize_message

        poses, markers, resources = viewers.from_snapshot(snapshot, self.dt_ns / 1e9, self.scene)
        step = int(snapshot.step)
        self._write(graph.POSES, step, serialize_message(poses), True)
        self._write(graph.MARKERS, step, serialize_message(markers), True)
        self._write(graph.RESOURCES, step, serialize_message(resources), True)

    def _on_statuses(self, data: bytes) -> None:
        """A robot process's statuses of a step: at the decimation, each live robot's row to
        its own topic as its RobotStatus (robots' broadcasts are what anyone may publish:
        check them)."""
        step = step_of(data)
        if self.closed or step % self.status_every:
            return
        try:
            _, rows = self.rows_reader.read(data)
            problem = rows_problem(rows, self.roster, step)
        except MalformedRows as error:
            problem = str(error)
        if problem is not None:
            self.rejected.drop(graph.STATUSES, problem)
            return
        if not rows.live.all():
            rows = status_rows.take(rows, np.flatnonzero(rows.live))  # a robot out of the arena broadcasts nothing
        for robot, status in self.cdr.statuses(rows, step):
            self._write(graph.status_topic(robot), step, status, True)

    def _on_finished(self, msg: Any) -> None:
        self.final_step = int(msg.step)
        self._maybe_close()

    def _maybe_close(self) -> None:
        if self.final_step is None or self.closing is not None:
            return
        if any(self.latest.get(t, -1) < self.final_step + offset for t, offset in self.final_topics):
            return
        # Messages of other topics sent just before the end (the nest's last counts) may still
        # be in flight: linger a moment, then close.
        self.closing = self.create_timer(0.5, self._close_and_stop)

    def _close_and_stop(self) -> None:
        self.close()
        import rclpy

        rclpy.shutdown()

    def close(self) -> None:
        """Finalise the bag (idempotent)."""
        if not self.closed:
            self.closed = True
            self.writer.__exit__(None, None, None)


def main(argv: list[str] | None = None) -> int:
    """Run the recorder; SIGINT/SIGTERM finalise the bag."""
    return node_main("recorder", "Record a run to a rosbag2 MCAP folder.",
                     lambda args: [RecorderNode(args.config, args.bag)], argv,
                     extra=[("--bag", "bag folder to create")])

if __name__ == "__main__":
    sys.exit(main())
