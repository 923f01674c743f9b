"""``nest``: the CAITA information centre behind the /nest/report service.

Both legs pass the radio's noise: a lost request never reaches the centre, a lost reply
reaches the centre but not the robot (the centre has already changed its table). Each
report's leg counts go to /radio/stats; at the status decimation the centre's view of the
demand goes to /nest/demand_supply (the CAITA side of the perception error).
"""
from __future__ import annotations

import collections
import os
import sys
import time
from typing import Any

from rclpy.node import Node

from aita_allocators import graph
from aita_allocators.algorithms import create_information_centre, uses_nest
from aita_allocators.core.aita import potential_ceiling
from aita_allocators.core.interface import Context
from aita_allocators.core.random import CounterRandom
from aita_allocators.ros import convert, qos
from aita_allocators.ros.pinning import SealedPublisher, fix_parameters, subscribe_sealed
from aita_allocators.ros.runtime import node_main
from aita_allocators.ros.seal import Opener, Sealer, load_run_key
from aita_allocators.ros.sensing_bytes import MalformedSensing, SensingReader
from aita_allocators.ros.validate import Rejections, report_problem
from aita_msgs.msg import DemandSupply, NestReady, RadioStats, WorldSensing
from aita_msgs.srv import Report
from aita_sim import warm_up
from aita_sim.nest import exchange
from aita_sim.radio import Medium
from aita_sim.recording import messages
from aita_sim.ros.parameters import declared_experiment


class NestNode(Node):
    """The information centre as a service."""

    def __init__(self, config_file: str) -> None:
        super().__init__("nest")
        exp = declared_experiment(self, config_file)
        self.exp = exp
        rng = CounterRandom(exp.run.seed)
        context = Context(roster=exp.run.robots, demand=exp.demand, gone_after=exp.run.gone_after, rng=rng)
        # Under allocators without a nest side the node idles (it still announces itself).
        self.information_centre = create_information_centre(exp.run.allocator, exp.allocator_params, context) \
            if uses_nest(exp.run.allocator) else None
        self.medium = Medium(exp.radio, rng)
        # Compiled before the nest can announce itself: a reply later than ros.report_timeout_s
        # counts as lost, and a first report that compiles could take that long.
        warm_up.nest(exp)
        self.key = load_run_key(config_file)
        self.rejected = Rejections(self.get_logger())
        self.stats_pub = SealedPublisher(self, RadioStats, graph.RADIO_STATS, qos.COUNTERS, self.key)
        self.view_pub = SealedPublisher(self, DemandSupply, graph.NEST_VIEW, qos.COUNTERS, self.key)
        self.requests = Opener(self.key)
        self.replies = Sealer(self.key)
        # Each robot's report of a step is taken once; asked again (the robot retrying after a
        # forged reply, or a replayed copy of its request racing it), the nest answers the same.
        self.answered: collections.OrderedDict[tuple[int, int], Report.Response] = collections.OrderedDict()
        self.create_service(Report, graph.REPORT_SERVICE, self._on_report)
        self.step_sub: Any = None
        self.sensing_reader = SensingReader()
        self.latest_step = 0
        self.viewed_step = -1
        self.ready_pub = SealedPublisher(self, NestReady, graph.NEST_READY, qos.LATCHED, self.key)
        self.clients_needed = exp.run.robots if uses_nest(exp.run.allocator) else 0
        # The world waits for the nest to hear its steps only under CAITA or a scheduled nest
        # outage; otherwise reading every step's sensing was most of the idle nest's CPU.
        self.hears_steps = uses_nest(exp.run.allocator) or exp.world.faults.nest_down_at is not None
        aita = getattr(exp.allocator_params, "aita", None)
        self.potential_max = potential_ceiling(aita) if aita is not None else 3
        self._timer = self.create_timer(0.05, self._tick)
        # A nest that cannot announce itself holds the run: after ros.step_timeout_s it says why.
        self.waiting_since = time.perf_counter()
        self.wait_reported = False
        fix_parameters(self, self.rejected)

    def _tick(self) -> None:
        # The recorder takes the nest's view only under CAITA.
        viewed = self.view_pub.get_subscription_count() >= 1 or not self.clients_needed
        if self.hears_steps and self.step_sub is None and self.stats_pub.get_subscription_count() >= 1 and viewed:
            self.step_sub = subscribe_sealed(self, WorldSensing, graph.SENSING, self._on_step, qos.LOCKSTEP_LIVE,
                                             self.key, self.rejected, raw=True)
        # Announced once its own reader hears the world too (a reader matched after the first
        # step went out would start at the second), and every robot's client found the service.
        clients = self.count_clients(graph.REPORT_SERVICE)
        world_heard = self.step_sub is not None and self.step_sub.get_publisher_count() >= 1
        if not self.hears_steps or (world_heard and clients >= self.clients_needed):
            self._announce()
            self._timer.cancel()
            # Announce again every second: a flood on /nest/ready must not hide this nest for good.
            self.create_timer(1.0, self._announce)
        elif not self.wait_reported and time.perf_counter() - self.waiting_since > self.exp.ros.step_timeout_s:
            self.wait_reported = True
            self.get_logger().warn(
                f"not announced after {self.exp.ros.step_timeout_s:.0f} s: readers of its counts "
                f"{self.stats_pub.get_subscription_count()} (needs 1), of its view "
                f"{self.view_pub.get_subscription_count()} (needs {min(1, self.clients_needed)}), "
                f"sensing {'heard' if world_heard else 'not heard'}, report clients {clients} of {self.clients_needed}")

    def _announce(self) -> None:
        self.ready_pub.publish(NestReady(step=self.viewed_step + 1, pid=os.getpid()))

    def _on_step(self, data: bytes) -> None:
        try:
            step = self.sensing_reader.read(data).step  # the nest only learns the step
        except MalformedSensing as error:
            self.rejected.drop(graph.SENSING, str(error))
            return
        if step <= self.viewed_step:
            return  # the world sends a step again when a robot is slow to answer
        first = self.viewed_step < 0
        self.viewed_step = step
        if first and self._timer.is_canceled():
            # The nest tells the world it hears its steps (the world resends its last one until
            # then): its reader is volatile and may have matched after the first step went out,
            # and a respawned nest's match count may still hold the dead nest's reader.
            self._announce()
        reachable = self.exp.world.faults.nest_reachable(step)
        if self.information_centre is not None and reachable and step % self.exp.record.status_every == 0:
            view = self.information_centre.view(step)
            self.view_pub.publish(messages.demand_supply(step, self.exp.run.dt, view.demand, view.supply, 0))

    def _on_report(self, request: Report.Request, response: Report.Response) -> Report.Response:
        sealed = self.requests.message_problem(graph.REPORT_SERVICE, request)
        report = (int(request.step), int(request.robot_id))
        if (sealed is None or sealed.startswith("replayed")) and report in self.answered:
            return self.replies.seal_message(graph.REPORT_SERVICE, self.answered[report])
        problem = sealed or report_problem(request, self.exp.run.robots, self.latest_step, self.potential_max)
        if problem is None and self.information_centre is None:
            problem = f"allocator {self.exp.run.allocator} has no nest side"
        if problem is not None or self.information_centre is None:
            self.rejected.drop(graph.REPORT_SERVICE, problem or "no nest side")
            response.delivered = False
            return response  # unsealed: the robot ignores it
        self.latest_step = int(request.step)
        legs = exchange(self.information_centre, self.medium, convert.reports_from_request(request))
        if legs.answered[0]:
            convert.fill_response(response, legs)
        else:
            response.delivered = False
        self.stats_pub.publish(RadioStats(step=int(request.step), **legs.counts.as_dict()))
        self.answered[report] = response
        while len(self.answered) > 4 * self.exp.run.robots:
            self.answered.popitem(last=False)
        return self.replies.seal_message(graph.REPORT_SERVICE, response)


def main(argv: list[str] | None = None) -> int:
    """Run the nest node."""
    return node_main("nest", "The CAITA nest node.", lambda args: [NestNode(args.config)], argv)

if __name__ == "__main__":
    sys.exit(main())
