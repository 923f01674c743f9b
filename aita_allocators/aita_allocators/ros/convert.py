"""Conversions between the core's arrays and aita_msgs messages, for every node.

The core works on batches; a ROS robot node is a batch of one, reading its own row of the
world's sensing and of the radio's delivery. These functions keep the two engines' data
identical (the statuses' rows are :mod:`aita_allocators.ros.status_rows`).
"""
from __future__ import annotations

import array
from typing import Any, NamedTuple

import numpy as np

from aita_allocators.algorithms.information_centre import Reports
from aita_allocators.core.interface import Decision, Inbox, NestReply, Observation, Packets
from aita_allocators.ros.sensing_bytes import Sensing
from aita_msgs.msg import WorldSensing
from aita_msgs.srv import Report


def sequence(code: str, values: np.ndarray, dtype: type) -> array.array:
    """An unbounded sequence field from an array in one copy (the generated setters take
    array.array as is, but check a numpy array element by element in Python)."""
    out = array.array(code)
    out.frombytes(np.ascontiguousarray(values, dtype).tobytes())
    return out


class Sensed(NamedTuple):
    """One robot's row of a step's :class:`WorldSensing` (a tuple: a robot process makes one
    per robot and step, and a frozen dataclass costs ~1 us more to make)."""

    step: int
    robot: int
    live: bool
    carrying: bool
    area: int
    pose: tuple[float, float, float]
    work: np.ndarray  # uint32 [3]
    nest_down: bool


def sensed_rows(msg: Sensing, robots: list[int]) -> list[Sensed]:
    """The rows of ``robots`` (a robot process's), the message read once for all of them."""
    step, down = int(msg.step), bool(msg.nest_down)
    live, carrying, area = msg.live.tolist(), msg.carrying.tolist(), msg.area.tolist()
    x, y, theta = (np.asarray(v, np.float64).tolist() for v in (msg.x, msg.y, msg.theta))
    work = np.asarray(msg.work_done, np.uint32).reshape(-1, 3)
    return [Sensed(step=step, robot=r, live=bool(live[r]), carrying=bool(carrying[r]), area=int(area[r]),
                   pose=(x[r], y[r], theta[r]), work=work[r], nest_down=down) for r in robots]


def observation(seen: Sensed, packet: Packets | None, reply: Report.Response | None, nothing: Inbox) -> Observation:
    """One robot's observation of a step, as a batch of one (``packet``: the one broadcast the
    radio delivered to it, or None: then the inbox is ``nothing``, the robot's empty inbox)."""
    ids = np.array([seen.robot], np.int64)
    box = Inbox(packet=_FIRST, packets=packet) if packet is not None else nothing
    if reply is None or not reply.delivered:
        nest = _NO_REPLY
    else:
        nest = NestReply.nothing(1)
        nest.delivered[0] = True
        nest.task[0], nest.state[0] = reply.task, reply.state
        nest.potential[0] = np.asarray(reply.potentials, np.int16)
    return Observation(step=seen.step, robot_ids=ids, carrying=_FLAG[seen.carrying],
                       in_dump=_FLAG[seen.area == _DUMP], work_done=seen.work[None, :],
                       inbox=box, reply=nest, active=_FLAG[seen.live])


# Read by every observation of a batch of one (allocators never write to an observation):
# the inbox row pointing at its one packet, no reply, and a batch of one False or True.
_FIRST = np.zeros(1, np.int64)
_NO_REPLY = NestReply.nothing(1)
_FLAG = (np.zeros(1, bool), np.ones(1, bool))
_DUMP = int(WorldSensing.AREA_DUMP)


def report_request(step: int, robot: int, decision: Decision, seen: Sensed) -> Report.Request:
    """A CAITA report from a robot's decision and sensing."""
    request = Report.Request(step=step, robot_id=robot, task=int(decision.task[0]), state=int(decision.state[0]),
                             carrying=seen.carrying)
    request.potentials = np.asarray(decision.potential[0], np.uint8)
    request.work_done = np.asarray(seen.work, np.uint32)
    return request


def reports_from_request(request: Report.Request) -> Reports:
    """The nest's batch of one from a service request."""
    return Reports(step=int(request.step), robot_ids=np.array([request.robot_id], np.int64),
                   task=np.array([request.task], np.int8), state=np.array([request.state], np.int8),
                   potential=np.asarray(request.potentials, np.int16)[None, :],
                   work=np.asarray(request.work_done, np.uint32)[None, :], carrying=np.array([bool(request.carrying)]))


def fill_response(response: Report.Response, reply: Any, row: int = 0) -> Report.Response:
    """The service response from row ``row`` of the nest's answer (any object with ``task``,
    ``state``, ``potential`` and ``demand`` rows: the centre's replies, or an exchange)."""
    response.delivered = True
    response.task = int(reply.task[row])
    response.state = int(reply.state[row])
    response.potentials = np.asarray(reply.potential[row], np.uint8)
    response.demand = np.asarray(reply.demand[row], np.float64)
    return response
