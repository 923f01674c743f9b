"""A message's arrays straight from and to its CDR bytes, as raw subscriptions hand them and
publishers send them.

The layout is the message class's own (its rosidl ``SLOT_TYPES``): a message is flattened into
its primitive leaves (nested messages inlined, ``statuses.robot_id``), each aligned to its size
from the body's start as CDR aligns it, a sequence as its uint32 length and then its elements
(aligned only when there are any, as Fast CDR writes them). Each leaf is one ``np.frombuffer``
view into the bytes: a status table of 20 robots and 800 gossip entries reads in ~30 us, where
rclpy's ``deserialize_message`` builds the message in ~110 us and the table's arrays cost ~80 more.
:class:`CdrWriter` writes the same layout from arrays (padding as zeros), where filling rclpy's
message and serialising it cost ~60 us for a robot process's statuses.

Strings and sequences or arrays of messages are not read (the lock-step tables have none) and
are refused when a reader or writer is made. Tests compare every leaf with rclpy's own reading
over random messages, empty sequences included, and rclpy's reading of what the writer writes.
"""
from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

_DTYPES = {
    "boolean": "u1", "octet": "u1", "char": "u1", "uint8": "u1", "int8": "i1", "uint16": "<u2", "int16": "<i2",
    "uint32": "<u4", "int32": "<i4", "uint64": "<u8", "int64": "<i8", "float": "<f4", "double": "<f8",
}
_LITTLE_ENDIAN_CDR = b"\x00\x01"


class MalformedCdr(ValueError):
    """Bytes that are not a message of the reader's type (cut short, or not little-endian CDR)."""


class UnreadableType(TypeError):
    """A message type with a field the reader does not read (strings, messages in arrays)."""


@dataclass(frozen=True)
class Leaf:
    """One primitive field of a flattened message: ``count`` elements of ``dtype``, or for a
    sequence as many as its length says."""

    name: str  # dotted path from the message, e.g. "statuses.robot_id"
    dtype: np.dtype[Any]
    count: int  # 1 for a scalar, the size of a fixed array, 0 for a sequence
    sequence: bool


def leaves(msg_class: Any, prefix: str = "") -> list[Leaf]:
    """The primitive leaves of a message class, in the order CDR writes them."""
    from rosidl_parser.definition import AbstractSequence, Array, BasicType, NamespacedType

    out: list[Leaf] = []
    for name, slot in zip(msg_class.get_fields_and_field_types(), msg_class.SLOT_TYPES):
        path = prefix + name
        if isinstance(slot, NamespacedType):
            module = importlib.import_module(".".join(slot.namespaces))
            out.extend(leaves(getattr(module, slot.name), path + "."))
        elif isinstance(slot, BasicType):
            out.append(Leaf(path, _dtype(path, slot.typename), 1, False))
        elif isinstance(slot, (Array, AbstractSequence)) and isinstance(slot.value_type, BasicType):
            dtype = _dtype(path, slot.value_type.typename)
            fixed = isinstance(slot, Array)
            out.append(Leaf(path, dtype, int(slot.size) if fixed else 0, not fixed))
        else:
            raise UnreadableType(f"{msg_class.__name__}.{path}: {type(slot).__name__} fields are not read")
    return out


def _dtype(path: str, typename: str) -> np.dtype[Any]:
    if typename not in _DTYPES:
        raise UnreadableType(f"{path}: {typename} is not read")
    return np.dtype(_DTYPES[typename])


def _plan(leaves_: list[Leaf]) -> list[tuple[str, np.dtype[Any], int, int, int, bool]]:
    """Per leaf: name, dtype, element size, alignment, count (0: a sequence), sequence."""
    return [(leaf.name, leaf.dtype, leaf.dtype.itemsize, min(leaf.dtype.itemsize, 8), leaf.count, leaf.sequence)
            for leaf in leaves_]


class CdrReader:
    """Reads messages of one type from their CDR bytes."""

    def __init__(self, msg_class: Any) -> None:
        self.leaves = leaves(msg_class)
        self._plan = _plan(self.leaves)

    def read(self, data: bytes) -> dict[str, np.ndarray]:
        """Every leaf of the message in ``data`` (header included), as read-only views of the
        bytes (a scalar as an array of one); raises :class:`MalformedCdr`."""
        if data[:2] != _LITTLE_ENDIAN_CDR:
            raise MalformedCdr("not little-endian CDR")
        end = len(data) - 4
        out: dict[str, np.ndarray] = {}
        pos = 0  # from the body's start, after the 4-byte header
        for name, dtype, size, align, count, sequence in self._plan:
            if sequence:
                pos = (pos + 3) & -4
                if pos + 4 > end:
                    raise MalformedCdr(f"{name}: cut short")
                count = int.from_bytes(data[4 + pos:8 + pos], "little")
                pos += 4
                if count and align > 1:
                    pos = (pos + align - 1) & -align
            else:
                pos = (pos + align - 1) & -align
            if pos + count * size > end:
                raise MalformedCdr(f"{name}: {count} elements do not fit")
            out[name] = np.frombuffer(data, dtype, count, 4 + pos)
            pos += count * size
        return out


class CdrWriter:
    """Writes messages of one type from arrays."""

    def __init__(self, msg_class: Any) -> None:
        self.leaves = leaves(msg_class)
        self._plan = _plan(self.leaves)

    def write(self, values: Mapping[str, Any]) -> bytes:
        """The CDR bytes (header included) of the message whose leaves, by dotted name, are
        ``values``: a scalar, a fixed array's elements, a sequence's elements (flat)."""
        placed: list[tuple[int, int, np.ndarray]] = []  # where its length goes (-1: none), where its data
        pos = 0
        for name, dtype, _size, align, count, sequence in self._plan:
            data = np.ascontiguousarray(values[name], dtype).reshape(-1)
            at_length = -1
            if sequence:
                pos = (pos + 3) & -4
                at_length, pos = pos, pos + 4
                if data.shape[0] and align > 1:
                    pos = (pos + align - 1) & -align
            else:
                if data.shape[0] != count:
                    raise ValueError(f"{name}: {data.shape[0]} values for {count}")
                pos = (pos + align - 1) & -align
            placed.append((at_length, pos, data))
            pos += data.nbytes
        out = bytearray(4 + pos)
        out[:2] = _LITTLE_ENDIAN_CDR
        for at_length, at, data in placed:
            if at_length >= 0:
                out[4 + at_length:8 + at_length] = data.shape[0].to_bytes(4, "little")
            out[4 + at:4 + at + data.nbytes] = data.tobytes()
        return bytes(out)
