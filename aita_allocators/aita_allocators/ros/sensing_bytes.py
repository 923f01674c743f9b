"""The world's sensing (``WorldSensing``) straight from and to its CDR bytes.

The world writes each step's sensing from its arrays, and the robot processes, the radio and
the nest read it as views of the bytes (:mod:`aita_allocators.ros.cdr_bytes`): rclpy's
message class cost the world ~70 us a step to fill and serialise at 40 robots, and every
reader as much again to deserialise, on the lock step's path.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aita_allocators.ros.cdr_bytes import CdrReader, CdrWriter, MalformedCdr
from aita_allocators.ros.validate import sensing_problem
from aita_msgs.msg import WorldSensing

_SEAL = np.zeros(32, np.uint8)


class MalformedSensing(ValueError):
    """Bytes that are not a ``WorldSensing`` message."""


@dataclass(frozen=True)
class Sensing:
    """One step's sensing, row ``i`` robot ``i`` (read-only views of the message's bytes)."""

    step: int
    nest_down: bool
    live: np.ndarray  # uint8 [N], 0 or 1
    carrying: np.ndarray  # uint8 [N], 0 or 1
    area: np.ndarray  # uint8 [N], WorldSensing.AREA_*
    x: np.ndarray  # float64 [N]
    y: np.ndarray  # float64 [N]
    theta: np.ndarray  # float64 [N]
    work_done: np.ndarray  # uint32 [3 N]


class SensingReader:
    """Reads the sensing's bytes."""

    def __init__(self) -> None:
        self._cdr = CdrReader(WorldSensing)

    def read(self, data: bytes) -> Sensing:
        """The sensing in ``data`` (raises :class:`MalformedSensing`)."""
        try:
            a = self._cdr.read(data)
        except MalformedCdr as error:
            raise MalformedSensing(f"malformed CDR: {error}") from None
        return Sensing(step=int(a["step"][0]), nest_down=bool(a["nest_down"][0]), live=a["live"],
                       carrying=a["carrying"], area=a["area"], x=a["x"], y=a["y"], theta=a["theta"],
                       work_done=a["work_done"])

    def checked(self, data: bytes, roster: int) -> Sensing | str:
        """The sensing in ``data``, or what is wrong with it (not such a message, or not the
        sensing of a roster of ``roster``: :func:`~aita_allocators.ros.validate.sensing_problem`)."""
        try:
            sensing = self.read(data)
        except MalformedSensing as error:
            return str(error)
        return sensing_problem(sensing, roster) or sensing


class SensingWriter:
    """Writes the sensing's bytes (the seal left zeroed for the publisher to fill)."""

    def __init__(self) -> None:
        self._cdr = CdrWriter(WorldSensing)

    def write(self, step: int, stamp_ns: int, nest_down: bool, live: np.ndarray, carrying: np.ndarray,
              area: np.ndarray, pose: np.ndarray, heading: np.ndarray, work: np.ndarray) -> bytes:
        """The message of one step: robot ``i``'s row of each array (``pose`` [N, 2])."""
        return self._cdr.write({
            "step": step, "seal": _SEAL, "stamp.sec": stamp_ns // 1_000_000_000,
            "stamp.nanosec": stamp_ns % 1_000_000_000, "nest_down": nest_down, "live": live, "carrying": carrying,
            "area": area, "x": pose[:, 0], "y": pose[:, 1], "theta": heading, "work_done": work})
