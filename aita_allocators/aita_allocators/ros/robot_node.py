"""``robot_<i>``: one robot's allocator as a ROS 2 node (a thin adapter around the core).

Per step: wait for the world's sensing and (for allocators that talk) the radio's inbox of
that step, run the allocator on a batch of one, broadcast the status, for CAITA call the
nest's report service and keep the reply for the next step, then publish the assignment.
The world advances only when every robot has answered, so each step's inputs are complete
before anyone acts: the run is the in-process run, message for message.

Run a group of robots in one process: ``python -m aita_allocators.ros.robot_node --config
RUN/config.yaml --robots 0-19``.
"""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from rclpy.node import Node

from aita_allocators import graph
from aita_allocators.algorithms import create, uses_nest
from aita_allocators.core.interface import Context
from aita_allocators.core.random import CounterRandom
from aita_allocators.ros import convert, qos
from aita_allocators.ros.runtime import node_main
from aita_allocators.ros.validate import Rejections, inbox_problem, sensing_problem
from aita_allocators.run_config import run_config_from_mapping
from aita_msgs.msg import Assignment, RadioPacket, RobotSensing, RobotStatus
from aita_msgs.srv import Report


class RobotNode(Node):
    """The allocator of one robot."""

    def __init__(self, robot: int, config_file: str) -> None:
        super().__init__(graph.node_name(robot))
        self.declare_parameter("robot_id", robot)
        self.declare_parameter("config_file", config_file)
        self.robot = int(self.get_parameter("robot_id").value)
        exp = run_config_from_mapping(yaml.safe_load(Path(str(self.get_parameter("config_file").value)).read_text()))
        self.exp = exp
        self.roster = exp.run.robots
        self.status_every = exp.record.status_every
        context = Context(roster=self.roster, demand=exp.demand, gone_after=exp.run.gone_after,
                          rng=CounterRandom(exp.run.seed))
        self.allocator = create(exp.run.allocator, exp.allocator_params, context)
        self.state = self.allocator.initial_state(np.array([self.robot], np.int64))
        self.talks = self.allocator.broadcasts
        self.uses_nest = uses_nest(exp.run.allocator)
        self.sensing: dict[int, RobotSensing] = {}
        self.inbox: dict[int, RadioPacket] = {}
        self.reply: Report.Response | None = None
        self.busy_step: int | None = None
        self.rejected = Rejections(self.get_logger())
        self.done_step = -1
        self.pending_steps = exp.ros.pending_steps
        self.report_timeout_s = exp.ros.report_timeout_s
        r = self.robot
        self.create_subscription(RobotSensing, graph.sensing_topic(r), self._on_sensing, qos.STATE)
        if self.talks:
            self.create_subscription(RadioPacket, graph.inbox_topic(r), self._on_inbox, qos.STATE)
        self.status_pub = self.create_publisher(RobotStatus, graph.status_topic(r), qos.COUNTERS)
        self.report_client = self.create_client(Report, graph.REPORT_SERVICE) if self.uses_nest else None
        self.assignment_pub: Any = None
        self._ready_timer = self.create_timer(0.05, self._check_ready)

    def _check_ready(self) -> None:
        """Join the lock step once everything this robot talks to is matched: the world sees
        the assignment publisher only then, so no step-0 message can be lost."""
        subs = self.count_subscribers(graph.status_topic(self.robot))
        ok = self.status_pub.get_subscription_count() >= (2 if self.talks else 1) and subs >= 1
        ok &= self.count_publishers(graph.sensing_topic(self.robot)) >= 1
        if self.talks:
            ok &= self.count_publishers(graph.inbox_topic(self.robot)) >= 1
        if self.report_client is not None:
            ok &= self.report_client.service_is_ready()
        if ok:
            self._ready_timer.cancel()
            self.assignment_pub = self.create_publisher(Assignment, graph.assignment_topic(self.robot), qos.STATE)

    def _on_sensing(self, msg: RobotSensing) -> None:
        problem = sensing_problem(msg, self.robot)
        if problem is None and msg.step <= self.done_step:
            return  # the world sends a step again when our answer is slow to arrive
        if problem is not None:
            self.rejected.drop("sensing", problem)
            return
        self.sensing[int(msg.step)] = msg
        self._bound(self.sensing, "sensing")
        self._try_step()

    def _on_inbox(self, msg: RadioPacket) -> None:
        problem = inbox_problem(msg, self.robot, self.roster)
        if problem is None and msg.step <= self.done_step:
            problem = f"step {msg.step} already done"
        if problem is not None:
            self.rejected.drop("inbox", problem)
            return
        self.inbox[int(msg.step)] = msg
        self._bound(self.inbox, "inbox")
        self._try_step()

    def _bound(self, buffer: dict[int, Any], what: str) -> None:
        """Keep at most ``pending_steps`` steps of input: a robot that stopped stepping (its
        sensing stopped, or it fell far behind) drops the oldest instead of growing."""
        while len(buffer) > self.pending_steps:
            del buffer[min(buffer)]
            self.rejected.drop(what, "stale: more than ros.pending_steps steps buffered")

    def _try_step(self) -> None:
        if self.busy_step is not None:
            return
        ready = [k for k in self.sensing if not (self.talks and k > 0 and k not in self.inbox)]
        if not ready:
            return
        # In lock step only the newest step matters: older ones the world has moved past
        # (this robot was late), so they are dropped rather than answered.
        step = max(ready)
        for buffer in (self.sensing, self.inbox):
            for old in [k for k in buffer if k < step]:
                del buffer[old]
        sensing = self.sensing.pop(step)
        inbox = self.inbox.pop(step, None)
        self.done_step = step
        obs = convert.observation(sensing, inbox, self.reply, self.roster, self.allocator.data_width)
        self.reply = None
        self.state, decision = self.allocator.step(self.state, obs)
        live = bool(sensing.active)
        if live and (self.talks or step % self.status_every == 0):
            packets = self.allocator.packets(self.state)
            pose = [sensing.pose.x, sensing.pose.y, sensing.pose.theta]
            status = convert.status(step, 0, packets, decision, np.asarray(pose), bool(sensing.carrying),
                                    np.asarray(sensing.work_done))
            status.robot_id = self.robot
            self.status_pub.publish(status)
        answer = convert.assignment(step, self.robot, decision)
        if self.report_client is not None and live and bool(decision.report[0]) and not sensing.nest_down:
            self.busy_step = step
            future = self.report_client.call_async(convert.report_request(step, self.robot, decision, sensing))
            # A nest that died unannounced never answers: after the timeout the report counts as lost.
            timer = self.create_timer(self.report_timeout_s, lambda: self._on_reply(future, answer, timer, True))
            future.add_done_callback(lambda f: self._on_reply(f, answer, timer, False))
            return
        self._publish(answer)

    def _on_reply(self, future: Any, answer: Assignment, timer: Any, timed_out: bool) -> None:
        if self.busy_step != answer.step:
            return  # answered already (the reply raced the timeout)
        self.destroy_timer(timer)
        if timed_out:
            future.cancel()
            self.rejected.drop("reply", "no reply within ros.report_timeout_s: the report counts as lost")
        self.reply = None if timed_out else future.result()
        self.busy_step = None
        self._publish(answer)

    def _publish(self, answer: Assignment) -> None:
        self.assignment_pub.publish(answer)
        self._try_step()


def _ids(text: str) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out.extend(range(int(lo), int(hi or lo) + 1))
    return out


def main(argv: list[str] | None = None) -> int:
    """Host a group of robot nodes in this process."""
    return node_main("robot_node", "Run robot allocator nodes.",
                     lambda args: [RobotNode(r, args.config) for r in _ids(args.robots)], argv,
                     extra=[("--robots", "robot ids, e.g. 0-19 or 3,5")])

if __name__ == "__main__":
    sys.exit(main())
