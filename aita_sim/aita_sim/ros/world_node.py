"""``world``: owns the world model and keeps the node set in lock step.

Step k: publish /clock, the swarm's sensing (one message, a row per robot: who is live,
where, carrying what), the true demand and supply, and at their decimation the snapshot and
the viewers' poses and markers; then wait for every robot's status of step k, which carries
its assignment (a robot silent for ``ros.step_timeout_s``
is marked unresponsive: it stands still and stops counting, and the run goes on; it still
gets its sensing, and is readmitted when it answers a step in time), execute them, and go on
with k+1. At the end
condition it publishes the final demand/supply and snapshot, then /world/finished, and exits.

The run's timeline (end condition, faults, nest outage) is :class:`aita_sim.schedule.Schedule`,
the same object the in-process engine steps by. A scheduled nest outage is executed by the
launcher: the world announces the transition (:mod:`aita_sim.ros.control`) and holds step k
until the launcher acknowledges on stdin (the nest process is dead); at ``up`` it waits for
the acknowledgement (respawned) and then for the new nest's /nest/ready, so the outage
covers exactly the scheduled steps. The viewers' topics are built in :mod:`aita_sim.ros.viewers`.
The first step goes out once every robot process, the radio, the nest (CAITA) and the
recorder have announced themselves on their sealed ``*/ready`` topics; under CAITA the
second waits until the nest says it heard the first.
Everything it sends on aita_msgs topics is sealed with the run's key and it hears only sealed
statuses and announcements (:mod:`aita_allocators.ros.pinning`).
"""
from __future__ import annotations

import argparse
import queue
import sys
import threading
import time
from typing import Any

import numpy as np
from geometry_msgs.msg import PoseArray
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import PointCloud2
from visualization_msgs.msg import MarkerArray

from aita_allocators import graph
from aita_allocators.algorithms import available, uses_nest
from aita_allocators.core.random import CounterRandom
from aita_allocators.ros import qos, status_rows
from aita_allocators.ros.pinning import SealedPublisher, fix_parameters, subscribe_sealed
from aita_allocators.ros.runtime import node_main
from aita_allocators.ros.seal import load_run_key
from aita_allocators.ros.sensing_bytes import SensingWriter
from aita_allocators.ros.status_rows import MalformedRows
from aita_allocators.ros.validate import Rejections, rows_problem
from aita_msgs.msg import (
    DemandSupply,
    NestReady,
    RadioReady,
    RecorderReady,
    RobotsReady,
    RobotStatuses,
    WorldSensing,
    WorldSnapshot,
    WorldStep,
)
from aita_sim.recording import messages
from aita_sim.ros import control
from aita_sim.ros.parameters import declared_experiment
from aita_sim.ros.viewers import Scene, resource_cloud
from aita_sim.schedule import NestEvent, Schedule
from aita_sim.world.model import World


class WorldNode(Node):
    """The world, stepping only when every robot has answered."""

    def __init__(self, config_file: str) -> None:
        super().__init__("world")
        exp = declared_experiment(self, config_file)
        self.exp = exp
        self.schedule = Schedule(exp)
        self.viewer_every = exp.ros.viewer_every
        self.n = exp.run.robots
        self.dt = exp.run.dt
        self.world = World(exp.world, self.n, CounterRandom(exp.run.seed))
        self.scene = Scene(exp.world.robot.radius, self.world.arena)
        self.talks = available()[exp.run.allocator].broadcasts
        self.uses_nest = uses_nest(exp.run.allocator)
        key = load_run_key(config_file)
        self.rejected = Rejections(self.get_logger())
        # /clock and the viewers' topics are of standard types and carry no seal: no node of
        # the run reads them (the recorder makes its own from the sealed topics).
        self.clock_pub = self.create_publisher(Clock, graph.CLOCK, qos.STATE)
        self.sensing_pub = SealedPublisher(self, WorldSensing, graph.SENSING, qos.LOCKSTEP, key)
        self.demand_pub = SealedPublisher(self, DemandSupply, graph.DEMAND_SUPPLY, qos.COUNTERS, key)
        self.snapshot_pub = SealedPublisher(self, WorldSnapshot, graph.SNAPSHOT, qos.LATCHED, key)
        self.finished_pub = SealedPublisher(self, WorldStep, graph.FINISHED, qos.LATCHED, key)
        self.poses_pub = self.create_publisher(PoseArray, graph.POSES, qos.VIEWER)
        self.markers_pub = self.create_publisher(MarkerArray, graph.MARKERS, qos.VIEWER)
        self.resources_pub = self.create_publisher(PointCloud2, graph.RESOURCES, qos.VIEWER)
        # Raw: the rows are read from the bytes (rclpy's message classes cost ~6x as much).
        self.rows_reader = status_rows.RowsReader(RobotStatuses)
        subscribe_sealed(self, RobotStatuses, graph.STATUSES, self._on_statuses, qos.LOCKSTEP, key, self.rejected,
                         raw=True)
        # Per robot that answered this step: its task, state and go_home.
        self.answers: dict[int, tuple[int, int, bool]] = {}
        self.responsive = np.ones(self.n, bool)
        self.last = {"task": self.world.state.task.copy(), "state": self.world.state.state.copy(),
                     "go_home": np.zeros(self.n, bool)}
        self.waiting_since = 0.0
        self.resent = 0
        self._transition_done = -1
        # The nest outage: which nest instance (its PID) is up, and what the step waits for.
        self.faults = exp.world.faults
        self.nest_pid: int | None = None
        self.nest_next = 0  # the step the announcing nest says it waits to hear next
        self.sensing_writer = SensingWriter()
        self.last_sensing: bytes | None = None
        self.old_nest_pid: int | None = None
        # "down" | "up" | "respawned" while a nest transition runs; "nest" until the nest hears the step
        self.holding: str | None = None
        # When the current hold began, and whether it was reported as slow (a stuck outage must
        # say in the world's log what it waits for).
        self.held_since: float | None = None
        self.hold_reported = False
        self.control: queue.Queue[str] = queue.Queue()
        if self.uses_nest or self.faults.nest_down_at is not None:
            subscribe_sealed(self, NestReady, graph.NEST_READY, self._on_nest_ready, qos.LATCHED_READER, key,
                             self.rejected)
        self.recorder_ready = False
        subscribe_sealed(self, RecorderReady, graph.RECORDER_READY, self._on_recorder_ready, qos.LATCHED_READER, key,
                         self.rejected)
        self.robots_announced: set[int] = set()
        subscribe_sealed(self, RobotsReady, graph.ROBOTS_READY, self._on_robots_ready, qos.LATCHED_READER, key,
                         self.rejected)
        self.radio_ready = False
        if self.talks:
            subscribe_sealed(self, RadioReady, graph.RADIO_READY, self._on_radio_ready, qos.LATCHED_READER, key,
                             self.rejected)
        if self.faults.nest_down_at is not None:
            threading.Thread(target=self._read_control, daemon=True).start()
        self.started = False
        self.finished = False
        self.wall_started = 0.0
        self._timer = self.create_timer(0.05, self._tick)
        fix_parameters(self, self.rejected)

    # -------------------------------------------------------------------- start-up and timeouts

    def _graph_missing(self) -> list[str]:
        """The parts of the node graph that have not announced themselves yet."""
        # Sealed announcements only: every robot (each robot process names its robots), the
        # radio (allocators that talk), the nest under CAITA (every robot's client found its
        # service) and the recorder. Endpoint counts would do for the run alone, but any
        # process on the domain can inflate them; and since the run's topics are transient
        # local, a reader that matched late still gets the first step from the history.
        parts = (("robots", len(self.robots_announced) == self.n), ("radio", self.radio_ready or not self.talks),
                 ("nest", self.nest_pid is not None or not self.uses_nest), ("recorder", self.recorder_ready))
        return [name for name, ok in parts if not ok]

    def _graph_ready(self) -> bool:
        return not self._graph_missing()

    def _read_control(self) -> None:
        for line in sys.stdin:
            self.control.put(line.strip())

    def _on_recorder_ready(self, msg: RecorderReady) -> None:
        self.recorder_ready = True

    def _on_robots_ready(self, msg: RobotsReady) -> None:
        robots = np.asarray(msg.robots, np.int64)
        if robots.size and (robots.min() < 0 or robots.max() >= self.n):
            self.rejected.drop(graph.ROBOTS_READY, f"robot ids outside 0..{self.n - 1}")
            return
        self.robots_announced.update(robots.tolist())

    def _on_radio_ready(self, msg: RadioReady) -> None:
        self.radio_ready = True

    def _on_nest_ready(self, msg: NestReady) -> None:
        self.nest_pid = int(msg.pid)
        self.nest_next = int(msg.step)

    def _hold(self) -> bool:
        """True while a nest outage's transition is still in progress."""
        if self._holding():
            now = time.perf_counter()
            if self.held_since is None:
                self.held_since = now
            elif not self.hold_reported and now - self.held_since > self.exp.ros.step_timeout_s:
                self.hold_reported = True
                self.get_logger().warn(f"step {self.world.state.step}: held {now - self.held_since:.0f} s, "
                                       f"{self._hold_reason()}")
            return True
        if self.hold_reported and self.held_since is not None:
            # A warning too: the launcher runs the nodes at --log-level warn, and the two lines pair.
            self.get_logger().warn(f"step {self.world.state.step}: hold over after "
                                   f"{time.perf_counter() - self.held_since:.1f} s")
        self.held_since, self.hold_reported = None, False
        return False

    def _hold_reason(self) -> str:
        """What the current hold waits for, in words (for the log)."""
        if self.holding == "down":
            return "waiting for the launcher to say the nest process is dead"
        if self.holding == "up":
            return "waiting for the launcher to say a new nest process runs"
        if self.holding == "respawned":
            missing = self._graph_missing()
            return (f"waiting for the new nest's /nest/ready (nest pid {self.nest_pid}, the dead one's "
                    f"{self.old_nest_pid}" + (f"; not ready: {', '.join(missing)}" if missing else "") + ")")
        return f"waiting for the nest to hear step {self.world.state.step} (it last said {self.nest_next})"

    def _holding(self) -> bool:
        """One pass of the transition's state machine: True while it is not over."""
        if self.holding in ("down", "up"):
            try:
                self.control.get_nowait()
            except queue.Empty:
                return True
            self.holding = "respawned" if self.holding == "up" else None
        if self.holding == "respawned":
            if self.nest_pid is None or self.nest_pid == self.old_nest_pid or not self._graph_ready():
                return True
            self.holding = "nest"
        if self.holding == "nest":
            if self.nest_next < self.world.state.step and self.last_sensing is not None:
                # The nest must hear the world's steps before the next one goes out: its reader
                # may have matched after the last step went out (or, respawned, the match count
                # may still hold the dead nest's reader), so ask with the last step (robots and
                # radio have done it; the nest only learns the step).
                self.sensing_pub.publish_bytes(self.last_sensing)
                return True
            self.holding = None
        return False

    def _tick(self) -> None:
        if self.finished:
            return
        if self.holding is not None:
            if not self._hold():
                self._publish_step()
            return
        if not self.started:
            if self._graph_ready():
                self.started = True
                self.wall_started = time.perf_counter()
                self._tell(control.GraphComplete(robot_count=self.n))
                self._publish_step()
            return
        waited = time.perf_counter() - self.waiting_since
        if waited > self.exp.ros.resend_s * (self.resent + 1) and waited <= self.exp.ros.step_timeout_s:
            # A sample can be evicted from a reader's history (a flood on the topic, a slow
            # process): send this step's sensing again to the robots still silent.
            self.resent += 1
            self._send_sensing()
        if waited > self.exp.ros.step_timeout_s:
            silent = [i for i in np.flatnonzero(self._expected()) if i not in self.answers]
            if silent:
                ids = " ".join(str(int(i)) for i in silent)
                self.get_logger().warn(f"step {self.world.state.step}: robots {ids} unresponsive, going on")
                self._tell(control.RobotsUnresponsive(step=self.world.state.step, robots=tuple(int(i) for i in silent)))
                self.responsive[silent] = False
                self.world.state.failed[silent] = True
            self._advance()

    # -------------------------------------------------------------------- the lock step

    def _publish_step(self) -> None:
        w, s = self.world, self.world.state
        k = s.step
        event = self.schedule.nest_event(k)
        if self.holding is None and event is not None and self._transition_done != k:
            self._transition_done = k
            self.holding = "down" if event is NestEvent.DOWN else "up"
            self.old_nest_pid = self.nest_pid
            self._tell(control.NestTransition(event=event.value, step=k))
            return
        # The sensing first: the robots wait for it, while what follows is only recorded.
        self.answers.clear()
        self._send_sensing()
        self.waiting_since = time.perf_counter()
        self.resent = 0
        # /clock and the viewers' topics are for tools that may come and go (the recorder makes
        # its own): built only while someone listens.
        if self.clock_pub.get_subscription_count():
            self.clock_pub.publish(messages.clock(k, self.dt))
        tally = w.tally()
        demand = self.schedule.true_demand(k, tally.total_work)
        self.demand_pub.publish(messages.demand_supply(k, self.dt, demand, tally.supply, tally.processed))
        if k % self.exp.record.snapshot_every == 0:
            self.snapshot_pub.publish(messages.snapshot(s, self.dt))
        if (k % self.viewer_every == 0 or k % self.exp.record.snapshot_every == 0) and (
                self.poses_pub.get_subscription_count() or self.markers_pub.get_subscription_count()
                or self.resources_pub.get_subscription_count()):
            self._publish_viewers()
        if k % 100 == 0:
            self._tell(control.Progress(step=k, processed=w.processed()))

    def _send_sensing(self) -> None:
        w, s = self.world, self.world.state
        self.last_sensing = self.sensing_writer.write(s.step, messages.stamp_ns(s.step, self.dt),
                                                      not self.schedule.nest_reachable(s.step), w.live, s.carrying >= 0,
                                                      w.areas(), s.pos, s.heading, s.work)
        self.sensing_pub.publish_bytes(self.last_sensing)

    def _on_statuses(self, data: bytes) -> None:
        if not self.started or self.finished:
            return
        step = self.world.state.step
        # The whole rows are checked (not only the assignments they carry): a malformed
        # broadcast is no answer.
        try:
            leaves, rows = self.rows_reader.read(data)
            if int(leaves["step"][0]) != step:
                return  # a late duplicate (a resent step answered twice), not news
            problem = rows_problem(rows, self.n, step)
        except MalformedRows as error:
            problem = str(error)
        if problem is not None:
            self.rejected.drop(graph.STATUSES, problem)
            return
        for i, robot in enumerate(rows.robot_id.tolist()):
            if not self.responsive[robot] and not self._broken_down()[robot]:
                # A robot marked unresponsive answered this step in time: it was late, not dead.
                self.responsive[robot] = True
                self.world.state.failed[robot] = False
                self.get_logger().warn(f"step {step}: robot {robot} answered again, readmitted")
            self.answers[robot] = (int(rows.task[i]), int(rows.state[i]), bool(rows.go_home[i]))
        if all(i in self.answers for i in np.flatnonzero(self._expected())):
            self._advance()

    def _broken_down(self) -> np.ndarray:
        """Robots the fault schedule has broken down by now (dead for good, never readmitted)."""
        return self.schedule.broken_down(self.world.state.step)

    @staticmethod
    def _tell(event: control.Event) -> None:
        """One event line for the launcher."""
        print(control.format_event(event), flush=True)

    def _expected(self) -> np.ndarray:
        """Robots whose answer the step waits for: responsive and not broken down."""
        return self.responsive & ~self.world.state.failed

    def _advance(self) -> None:
        for i, (task, state, go_home) in self.answers.items():
            self.last["task"][i], self.last["state"][i], self.last["go_home"][i] = task, state, go_home
        failed_before = self.world.state.failed.copy()
        self.world.step(self.last["task"], self.last["state"], self.last["go_home"])
        broken = np.flatnonzero(self.world.state.failed & ~failed_before)
        if broken.size:
            # The launcher kills these robots' processes on this line (faults.fail_at).
            self._tell(control.RobotsFailed(step=self.world.state.step - 1, robots=tuple(int(i) for i in broken)))
        if self._done():
            self._finish()
        elif self.uses_nest and self.world.state.step == 1 and self.nest_next < 1:
            # The nest's reader is volatile (a respawned nest must not replay its predecessor's
            # steps): the first step may have gone out before it matched. Held until it says so.
            self.holding = "nest"
        else:
            self._publish_step()

    def _done(self) -> bool:
        return self.schedule.done(self.world.state.step, self.world.processed())

    def _finish(self) -> None:
        w, s = self.world, self.world.state
        k = s.step
        self.finished = True
        self.clock_pub.publish(messages.clock(k, self.dt))
        tally = w.tally()
        demand = self.schedule.true_demand(k, tally.total_work)
        self.demand_pub.publish(messages.demand_supply(k, self.dt, demand, tally.supply, tally.processed))
        self.snapshot_pub.publish(messages.snapshot(s, self.dt))
        self.finished_pub.publish(messages.world_step(s, w.live, self.dt))
        wall = time.perf_counter() - self.wall_started
        self._tell(control.Finished(step=k, processed=w.processed(), rejected=self.rejected.total, wall_s=wall))

    # -------------------------------------------------------------------- viewers (RViz, Foxglove)

    def _publish_viewers(self) -> None:
        s = self.world.state
        poses, markers = self.scene.poses_and_markers(s.step, self.dt, s.pos[:, 0], s.pos[:, 1], s.heading, s.task,
                                                      s.state, self.world.live)
        self.poses_pub.publish(poses)
        self.markers_pub.publish(markers)
        if s.step % self.exp.record.snapshot_every == 0:
            # The resources with the snapshots: between two, few of them move.
            self.resources_pub.publish(resource_cloud(s.step, self.dt, s.res_pos[:, 0], s.res_pos[:, 1], s.res_stage))


def main(argv: list[str] | None = None) -> int:
    """Run the world node; the process exits when the run is finished."""

    def make(args: argparse.Namespace) -> list[Any]:
        node = WorldNode(args.config)
        import rclpy

        def stop_when_finished() -> None:
            if node.finished:
                # Reliable delivery needs the writer alive until the recorder has the last messages.
                for pub in (node.demand_pub, node.snapshot_pub, node.finished_pub):
                    pub.wait_for_all_acked(Duration(seconds=10))
                rclpy.shutdown()

        node.create_timer(0.2, stop_when_finished)
        return [node]

    return node_main("world", "The world node.", make, argv)


if __name__ == "__main__":
    sys.exit(main())
