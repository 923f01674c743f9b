"""Smoke run of a two-process node set: proves custom messages and the report service flow.

The parent process plays a robot: it publishes ``aita_msgs/RobotStatus`` and waits for an
``aita_msgs/Assignment`` back for each, then calls the ``aita_msgs/srv/Report`` service.
The child process (``python -m aita_tools.smoke --serve``) plays the nest: it answers both.
"""
from __future__ import annotations

import argparse
import sys
import time

from aita_allocators.ros import dds
from aita_tools.processes import spawn_python, stop

STATUS_TOPIC = "/smoke/status"
ASSIGNMENT_TOPIC = "/smoke/assignment"
REPORT_SERVICE = "/smoke/report"


def _qos(depth: int):  # -> rclpy.qos.QoSProfile
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)


def serve() -> int:
    """The nest side: echo every status as an assignment and answer reports."""
    import rclpy
    from rclpy.executors import ExternalShutdownException

    from aita_msgs.msg import Assignment, RobotStatus
    from aita_msgs.srv import Report

    dds.contain()
    rclpy.init()
    node = rclpy.create_node("smoke_nest")
    publisher = node.create_publisher(Assignment, ASSIGNMENT_TOPIC, _qos(100))

    def on_status(status: RobotStatus) -> None:
        publisher.publish(Assignment(step=status.step, robot_id=status.robot_id, task=status.task, state=status.state))

    def on_report(request: Report.Request, response: Report.Response) -> Report.Response:
        response.delivered = True
        response.task = Assignment.NEST_PROCESSING
        response.state = Assignment.TEMP_WORKER
        response.demand = [float(w) for w in request.work_done]
        return response

    node.create_subscription(RobotStatus, STATUS_TOPIC, on_status, _qos(100))
    node.create_service(Report, REPORT_SERVICE, on_report)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def main(messages: int = 20, timeout_s: float = 30.0) -> int:
    """The robot side: start the nest process, exchange messages, print the proof."""
    containment = dds.contain()
    import rclpy

    from aita_msgs.msg import Assignment, RobotStatus
    from aita_msgs.srv import Report

    nest = spawn_python(["-m", "aita_tools.smoke", "--serve"])
    rclpy.init()
    node = rclpy.create_node("smoke_robot")
    received: list[Assignment] = []
    node.create_subscription(Assignment, ASSIGNMENT_TOPIC, received.append, _qos(100))
    publisher = node.create_publisher(RobotStatus, STATUS_TOPIC, _qos(100))
    client = node.create_client(Report, REPORT_SERVICE)
    deadline = time.monotonic() + timeout_s
    started = time.monotonic()
    try:
        while publisher.get_subscription_count() == 0 or not client.service_is_ready():
            if time.monotonic() > deadline or nest.poll() is not None:
                print("smoke: the nest process never appeared on the graph", file=sys.stderr)
                return 1
            rclpy.spin_once(node, timeout_sec=0.05)
        discovered_s = time.monotonic() - started
        # The echo subscription of the nest must also have matched us before we publish.
        while node.count_publishers(ASSIGNMENT_TOPIC) == 0 and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
        for step in range(messages):
            status = RobotStatus(step=step, robot_id=7, task=Assignment.FORAGING, state=Assignment.CORE_WORKER)
            status.work_done = [step, 0, 0]
            publisher.publish(status)
        while len(received) < messages and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
        request = Report.Request(step=messages, robot_id=7, task=Assignment.FORAGING, state=Assignment.CORE_WORKER)
        request.work_done = [3, 2, 1]
        future = client.call_async(request)
        rclpy.spin_until_future_complete(node, future, timeout_sec=max(0.1, deadline - time.monotonic()))
        reply = future.result()
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        stop(nest)
    steps_ok = sorted(a.step for a in received) == list(range(messages))
    report_ok = reply is not None and reply.delivered and reply.task == Assignment.NEST_PROCESSING
    print(f"smoke: ROS domain {containment.domain_id}, localhost only: {containment.localhost_only}")
    print(f"smoke: nest process discovered in {discovered_s:.2f} s")
    print(f"smoke: {len(received)}/{messages} aita_msgs/RobotStatus answered with aita_msgs/Assignment")
    if reply is not None:
        print(f"smoke: aita_msgs/srv/Report answered: delivered={reply.delivered} task={reply.task} "
              f"state={reply.state} demand={[float(d) for d in reply.demand]}")
    ok = steps_ok and report_ok
    print("smoke: OK, messages flow between processes" if ok else "smoke: FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--serve", action="store_true", help="run the nest side")
    if parser.parse_args().serve:
        sys.exit(serve())
    sys.exit(main())
