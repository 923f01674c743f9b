"""``robot_<i>``: one robot's allocator as a ROS 2 node (a thin adapter around the core).

Per step: take this robot's row of the world's sensing and (for allocators that talk) its
packet of the radio's delivery for that step, run the allocator on a batch of one, for CAITA
call the nest's report service and keep the reply for the next step, then answer with the one
status of the step, which carries the assignment the world executes and the broadcast the
radio filters. The world advances only when every robot has answered, so each step's inputs
are complete before anyone acts: the run is the in-process run, message for message.

The robots one process hosts form a :class:`RobotGroup`: the group holds one subscription to
each batched topic and hands every node its own row, and sends its nodes' statuses of a step
together (one message per process and step: messages between processes are what a step
costs); each node keeps its own allocator, state and nest client. The group hears only the
run's sealed messages and seals what it sends; a node seals its reports and takes only the
nest's sealed reply (:mod:`aita_allocators.ros.pinning`). Run a group:
``robot_node --config RUN/config.yaml --robots 0-19`` (the package's entry point).
"""
from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from rclpy.node import Node
from rclpy.parameter import Parameter

from aita_allocators import graph, warm_up
from aita_allocators.algorithms import create, uses_nest
from aita_allocators.core.interface import Context, Inbox, Packets
from aita_allocators.core.random import CounterRandom
from aita_allocators.ros import convert, qos, status_rows
from aita_allocators.ros.answers import Answer, AnswerPool, StepAnswers
from aita_allocators.ros.convert import Sensed
from aita_allocators.ros.pinning import SealedPublisher, fix_parameters, subscribe_sealed
from aita_allocators.ros.runtime import node_main
from aita_allocators.ros.seal import Opener, Sealer, load_run_key
from aita_allocators.ros.sensing_bytes import SensingReader
from aita_allocators.ros.status_rows import MalformedRows
from aita_allocators.ros.validate import Rejections, delivery_problem, rows_problem
from aita_allocators.run_config import RunConfig, run_config_from_mapping
from aita_msgs.msg import RadioDelivery, RobotsReady, RobotStatuses, WorldSensing
from aita_msgs.srv import Report


class RobotNode(Node):
    """The allocator of one robot."""

    def __init__(self, robot: int, config_file: str, exp: RunConfig, key: bytes) -> None:
        # No parameter or type-description services: a robot's parameters are fixed for the run
        # and read by nobody, and the seven services cost ~17 ms a node to make and 14 DDS
        # endpoints a node for every process to discover (560 at 40 robots).
        super().__init__(graph.node_name(robot), start_parameter_services=False,
                         parameter_overrides=[Parameter("start_type_description_service", value=False)])
        self.declare_parameter("robot_id", robot)
        self.declare_parameter("config_file", config_file)
        self.robot = int(self.get_parameter("robot_id").value)
        self.roster = exp.run.robots
        context = Context(roster=self.roster, demand=exp.demand, gone_after=exp.run.gone_after,
                          rng=CounterRandom(exp.run.seed))
        self.allocator = create(exp.run.allocator, exp.allocator_params, context)
        self.state = self.allocator.initial_state(np.array([self.robot], np.int64))
        self.talks = self.allocator.broadcasts
        self.nothing = Inbox.nothing(1, self.roster, self.allocator.data_width)  # an empty inbox, read-only
        self.sensing: dict[int, Sensed] = {}
        self.inbox: dict[int, Packets | None] = {}
        self.reply: Report.Response | None = None
        self.busy_step: int | None = None
        self.pending_calls: list[Any] = []
        # The report waiting for the nest's reply, and the step's answer it holds back.
        self.reporting: tuple[Report.Request, Answer] | None = None
        self.rejected = Rejections(self.get_logger())
        self.done_step = -1
        self.pending_steps = exp.ros.pending_steps
        self.report_timeout_s = exp.ros.report_timeout_s
        self.resend_s = exp.ros.resend_s
        self.report_client = self.create_client(Report, graph.REPORT_SERVICE) if uses_nest(exp.run.allocator) else None
        if self.report_client is not None:
            # One pair of timers for every report, started as it goes and stopped at its reply
            # (made and destroyed per report, they cost ~65 us of a CAITA step).
            self.report_timeout = self.create_timer(self.report_timeout_s, self._reply_timed_out)
            self.resend = self.create_timer(self.resend_s, self._resend)
            self.report_timeout.cancel()
            self.resend.cancel()
        self.requests = Sealer(key)
        self.replies = Opener(key)
        # Set by the group once it hears everything it needs (the world starts only once
        # every group has announced itself).
        self.answer: Any = None
        self.group: RobotGroup | None = None
        fix_parameters(self, self.rejected)

    def ready(self) -> bool:
        """Whether this robot's own links are up (the nest's service, for CAITA)."""
        return self.report_client is None or self.report_client.service_is_ready()

    def take_sensing(self, seen: Sensed) -> None:
        """This robot's row of a step's sensing."""
        if seen.step <= self.done_step:
            return  # the world sends a step again when our answer is slow to arrive
        self.sensing[seen.step] = seen
        self._bound(self.sensing, graph.SENSING)
        self.try_step()

    def take_packet(self, step: int, packet: Packets | None) -> None:
        """The broadcast the radio delivered to this robot for ``step`` (None: nothing)."""
        if step <= self.done_step:
            self.rejected.drop(graph.DELIVERY, f"step {step} already done")
            return
        self.inbox[step] = packet
        self._bound(self.inbox, graph.DELIVERY)
        self.try_step()

    def _bound(self, buffer: dict[int, Any], what: str) -> None:
        """Keep at most ``pending_steps`` steps of input: a robot that stopped stepping (its
        sensing stopped, or it fell far behind) drops the oldest instead of growing."""
        while len(buffer) > self.pending_steps:
            del buffer[min(buffer)]
            self.rejected.drop(what, "stale: more than ros.pending_steps steps buffered")

    def try_step(self) -> None:
        """Step as far as this robot's inputs allow."""
        sensing, inbox = self.sensing, self.inbox
        if not sensing or self.busy_step is not None or self.answer is None:
            return
        talks = self.talks
        ready = [k for k in sensing if not talks or k == 0 or k in inbox]
        if not ready:
            return
        # In lock step only the newest step matters: older ones the world has moved past
        # (this robot was late), so they are dropped rather than answered.
        step = max(ready) if len(ready) > 1 else ready[0]
        if len(sensing) > 1 or len(inbox) > 1:
            for buffer in (sensing, inbox):
                for old in [k for k in buffer if k < step]:
                    del buffer[old]
        seen = sensing.pop(step)
        packet = inbox.pop(step, None)
        self.done_step = step
        obs = convert.observation(seen, packet, self.reply, self.nothing)
        self.reply = None
        self.state, decision = self.allocator.step(self.state, obs)
        # The broadcast as views of the allocator's table: the group copies it when the answer
        # goes out, before this node steps again (a node waiting for the nest's reply does not).
        packets = self.allocator.packets(self.state) if self.talks and seen.live else None
        status = Answer(step, self.robot, seen.live, decision, packets, seen.pose, seen.carrying, seen.work)
        if self.report_client is not None and seen.live and bool(decision.report[0]) and not seen.nest_down:
            self.busy_step = step
            request = convert.report_request(step, self.robot, decision, seen)
            # A nest that died unannounced never answers: after the timeout the report counts as
            # lost. Until then the robot asks again every ros.resend_s: a request can go to a
            # server that is gone (a respawned nest's predecessor still matched), and the nest
            # answers a report it has taken with the same reply.
            self.reporting = (request, status)
            self.report_timeout.reset()
            self.resend.reset()
            self._call(request, status)
            return
        self._publish(status)

    def _call(self, request: Report.Request, status: Answer) -> None:
        if self.busy_step != status.step:
            return
        assert self.report_client is not None
        future = self.report_client.call_async(self.requests.seal_message(graph.REPORT_SERVICE, request))
        future.add_done_callback(lambda f: self._on_reply(f, request, status))
        self.pending_calls.append(future)

    def _on_reply(self, future: Any, request: Report.Request, status: Answer) -> None:
        if self.busy_step != status.step or future.cancelled():
            return  # answered already (the reply raced the timeout, or an earlier ask)
        reply = future.result()
        problem = self.replies.message_problem(graph.REPORT_SERVICE, reply)
        if problem is not None:
            # Not the nest's answer (another server on the service answered first): ask again.
            self.rejected.drop(graph.REPORT_SERVICE, f"reply: {problem}")
            self._call(request, status)
            return
        self._report_done(reply)
        self._publish(status)

    def _resend(self) -> None:
        if self.reporting is not None:
            self._call(*self.reporting)

    def _reply_timed_out(self) -> None:
        if self.reporting is None:
            return
        status = self.reporting[1]
        self.rejected.drop(graph.REPORT_SERVICE, "no reply within ros.report_timeout_s: the report counts as lost")
        self._report_done(None)
        self._publish(status)

    def _report_done(self, reply: Report.Response | None) -> None:
        self.report_timeout.cancel()
        self.resend.cancel()
        for future in self.pending_calls:
            if not future.done():
                future.cancel()
        self.reporting, self.pending_calls = None, []
        self.reply = reply
        self.busy_step = None

    def _publish(self, status: Answer) -> None:
        self.answer(status)
        self.try_step()


class RobotGroup:
    """The robot nodes of one process, fed by one subscription per batched topic."""

    def __init__(self, robots: list[int], config_file: str) -> None:
        exp = run_config_from_mapping(yaml.safe_load(Path(config_file).read_text()))
        key = load_run_key(config_file)
        self.key = key
        self.roster = exp.run.robots
        self.nodes = [RobotNode(r, config_file, exp, key) for r in robots]
        host = self.nodes[0]
        self.host = host
        host.group = self  # the group lives as long as its host node
        self.robots = [node.robot for node in self.nodes]
        self.robot_ids = np.array(self.robots, np.int64)
        # Per step answered so far, its rows (row i is robots[i]).
        self.pending: dict[int, StepAnswers] = {}
        self.slot = {robot: i for i, robot in enumerate(self.robots)}
        form = type(host.allocator.packets(host.state)) if host.talks else None
        self.answers = AnswerPool(self.robot_ids, self.roster, host.allocator.data_width, form)
        self.status_pub: Any = None
        self.talks = host.talks
        self.rejected = Rejections(host.get_logger())
        # The kernels compiled before the group can announce itself: the lock step times a
        # robot's steps, and a first step that compiles could take longer than it allows.
        warm_up.allocator(exp.run.allocator, exp.allocator_params, host.allocator.context)
        rows_problem(status_rows.empty(), self.roster, 0)
        status_rows.warm_up()
        self.sensing_reader = SensingReader()
        subscribe_sealed(host, WorldSensing, graph.SENSING, self._on_sensing, qos.LOCKSTEP, key, self.rejected,
                         raw=True)
        if self.talks:
            # Raw: the delivered rows are read from the bytes (rclpy's message classes cost ~6x as much).
            self.delivery_reader = status_rows.RowsReader(RadioDelivery)
            subscribe_sealed(host, RadioDelivery, graph.DELIVERY, self._on_delivery, qos.LOCKSTEP, key, self.rejected,
                             raw=True)
        self._ready_timer = host.create_timer(0.05, self._check_ready)

    def _check_ready(self) -> None:
        """Join the lock step once the group hears the world (and the radio) and every node's
        own links are up: create the status publisher, answer from the first step on (a
        sensing that came meanwhile waits in the nodes) and announce the group on its sealed
        topic, where the world waits for every robot before the first step. A reader that
        matches the status publisher late gets the first answers from its history (the topic
        is transient local), so no endpoint count has to be trusted."""
        ok = self.host.count_publishers(graph.SENSING) >= 1
        if self.talks:
            ok &= self.host.count_publishers(graph.DELIVERY) >= 1
        if not (ok and all(node.ready() for node in self.nodes)):
            return
        self._ready_timer.cancel()
        self.status_pub = SealedPublisher(self.host, RobotStatuses, graph.STATUSES, qos.LOCKSTEP, self.key)
        self.status_writer = status_rows.RowsWriter(RobotStatuses)  # rclpy's message classes cost ~2x
        ready_pub = SealedPublisher(self.host, RobotsReady, graph.ROBOTS_READY, qos.LATCHED, self.key)
        announcement = RobotsReady(step=0, pid=os.getpid(), robots=self.robots)
        ready_pub.publish(announcement)
        # Again every second: a flood on the topic must not hide the group for good.
        self.host.create_timer(1.0, lambda: ready_pub.publish(announcement))
        for node in self.nodes:
            node.answer = self._answer
        for node in self.nodes:
            node.try_step()

    def _answer(self, status: Answer) -> None:
        """Take a node's answer into its row; send the step's statuses once every node has
        answered (a step some node skipped, being late, goes out as it is when a newer one starts)."""
        step = status.step
        rows = self.pending.get(step)
        if rows is None:
            rows = self.pending[step] = self.answers.take()
        rows.put(self.slot[status.robot], status)
        if len(self.pending) > 1:
            for old in sorted(k for k in self.pending if k < step):
                self._send(old)
        if rows.count == len(self.nodes):
            self._send(step)

    def _send(self, step: int) -> None:
        """The step's answers as one message of rows."""
        rows = self.pending.pop(step)
        self.status_pub.publish_bytes(self.status_writer.write(rows.table(), step=step))
        self.answers.give_back(rows)

    def _on_sensing(self, data: bytes) -> None:
        msg = self.sensing_reader.checked(data, self.roster)
        if isinstance(msg, str):
            self.rejected.drop(graph.SENSING, msg)
            return
        for node, seen in zip(self.nodes, convert.sensed_rows(msg, self.robots)):
            node.take_sensing(seen)

    def _on_delivery(self, data: bytes) -> None:
        try:
            leaves, rows = self.delivery_reader.read(data)
        except MalformedRows as error:
            self.rejected.drop(graph.DELIVERY, str(error))
            return
        step = int(leaves["step"][0])
        packet = leaves["packet"].astype(np.int64)
        problem = delivery_problem(packet, len(rows), self.roster)
        if problem is None:
            # Only the broadcasts this process's robots received are read (and checked): the
            # others, most of a large swarm's delivery, are some other process's.
            received = packet[self.robot_ids]
            used = np.unique(received[received >= 0])
            rows = status_rows.take(rows, used)
            # The broadcasts were sent at the step before the delivery's.
            problem = rows_problem(rows, self.roster, step - 1)
        if problem is not None:
            self.rejected.drop(graph.DELIVERY, problem)
            return
        packets = status_rows.packets_of(rows, self.roster, self.host.allocator.data_width)
        for node, row in zip(self.nodes, np.searchsorted(used, received).tolist()):
            node.take_packet(step, packets.row(row) if packet[node.robot] >= 0 else None)


def _ids(text: str) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out.extend(range(int(lo), int(hi or lo) + 1))
    return out


def main(argv: list[str] | None = None) -> int:
    """Host a group of robot nodes in this process."""
    return node_main("robot_node", "Run robot allocator nodes.",
                     lambda args: RobotGroup(_ids(args.robots), args.config).nodes, argv,
                     extra=[("--robots", "robot ids, e.g. 0-19 or 3,5")])


if __name__ == "__main__":
    sys.exit(main())
