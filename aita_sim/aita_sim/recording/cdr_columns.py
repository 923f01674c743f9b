"""Many messages of one type serialised at once, from columns, to the CDR bytes rosbags'
generated serializer makes for each (a test compares them over random messages).

The layout comes from the typestore's own field definitions (the bag's types): a message
type is flattened into its primitive leaves (nested messages inlined, ``pose.x``), each leaf
aligned to its size from the body's start as CDR does, a sequence as its uint32 length and
then its elements (aligned only when there are any, as rosbags does). The offsets of every
leaf in every message are then a few array operations, and each leaf is written into one
buffer for all the messages at once, so a batch of hundreds of statuses costs about what
one costs through the per-message serializer (~30 us a status, its ~20 calls a message).

Strings and sequences or arrays of messages are not needed by the recorded types and are
refused when a layout is made.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

# rosbags' Nodetype values (rosbags.typesys.msg.Nodetype): BASE, NAME, ARRAY, SEQUENCE.
_BASE, _NAME, _ARRAY, _SEQUENCE = 1, 2, 3, 4

_DTYPES = {
    "bool": "u1", "byte": "u1", "char": "u1", "octet": "u1", "int8": "i1", "uint8": "u1", "int16": "<i2",
    "uint16": "<u2", "int32": "<i4", "uint32": "<u4", "int64": "<i8", "uint64": "<u8", "float32": "<f4",
    "float64": "<f8",
}

# CDR's encapsulation header, little endian (rosbags writes [0, 1] and two zero option bytes).
_HEADER = np.array([0, 1, 0, 0], np.uint8)


class UnsupportedLayout(TypeError):
    """A message type with a field the columnar serializer does not write (strings, or
    arrays or sequences of messages)."""


@dataclass(frozen=True)
class Leaf:
    """One primitive field of a flattened message: ``count`` elements of ``dtype`` in every
    message, or, for a sequence, as many as the message's length says."""

    name: str  # dotted path from the message, e.g. "stamp.sec"
    dtype: np.dtype[Any]
    count: int  # elements of a scalar (1) or fixed array; 0 for a sequence
    sequence: bool


def leaves(store: Any, typename: str, prefix: str = "") -> list[Leaf]:
    """The primitive leaves of a message type, in the order CDR writes them."""
    out: list[Leaf] = []
    for name, (kind, detail) in store.fielddefs[typename][1]:
        path = prefix + name
        if kind == _NAME:
            out.extend(leaves(store, detail, path + "."))
        elif kind == _BASE:
            out.append(Leaf(path, _dtype(typename, path, detail[0]), 1, False))
        elif kind in (_ARRAY, _SEQUENCE):
            (subkind, subdetail), length = detail
            if subkind != _BASE:
                raise UnsupportedLayout(f"{typename}.{path}: arrays and sequences of messages are not written")
            dtype = _dtype(typename, path, subdetail[0])
            out.append(Leaf(path, dtype, int(length), False) if kind == _ARRAY else Leaf(path, dtype, 0, True))
        else:
            raise UnsupportedLayout(f"{typename}.{path}: field kind {kind}")
    return out


def fixed_row(flat: list[Leaf]) -> np.dtype[Any]:
    """The structured dtype of a message's bytes up to its first sequence: the CDR header,
    then each leaf at its aligned offset. Those leaves sit at the same offsets in every
    message of the type, one such row per message."""
    offsets, pos = [], 0
    for leaf in flat:
        if leaf.sequence:
            break
        pos = _aligned(pos, leaf.dtype.itemsize)
        offsets.append(pos)
        pos += leaf.count * leaf.dtype.itemsize
    fixed = flat[:len(offsets)]
    formats = [(leaf.dtype, (leaf.count,)) if leaf.count > 1 else leaf.dtype for leaf in fixed]
    return np.dtype({"names": ["header"] + [leaf.name for leaf in fixed], "formats": [(np.uint8, 4), *formats],
                     "offsets": [0] + [4 + at for at in offsets], "itemsize": 4 + pos})


class ColumnReader:
    """Reads many messages of one type back into columns: the leaves before the first
    sequence, for every message at once (what a bag's reader needs of a run's per-step
    messages and statuses, ~0.3 us a message against ~15 through the per-message decoder).
    The layout comes from the definitions given (a bag's own, so older layouts read)."""

    def __init__(self, store: Any, typename: str) -> None:
        self.typename = typename
        self.row = fixed_row(leaves(store, typename))

    def read(self, messages: list[bytes | memoryview]) -> np.ndarray:
        """The fixed leaves of every message (little-endian CDR), a structured array [n]."""
        size = self.row.itemsize
        joined = b"".join(message[:size] for message in messages)
        if len(joined) != size * len(messages):
            raise ValueError(f"{self.typename}: a message shorter than its {size} bytes of fixed fields")
        rows = np.frombuffer(joined, self.row)
        if len(rows) and not (rows["header"][:, 1] == _HEADER[1]).all():
            raise ValueError(f"{self.typename}: a message not in little-endian CDR")
        return rows


def _dtype(typename: str, path: str, base: str) -> np.dtype[Any]:
    if base not in _DTYPES:
        raise UnsupportedLayout(f"{typename}.{path}: {base} is not written")
    return np.dtype(_DTYPES[base])


class ColumnSerializer:
    """Serialises batches of one message type from columns.

    :meth:`serialize` takes, for each leaf, an array of its values in every message: a scalar
    or fixed array broadcastable to ``[n, count]`` (one value may serve all), a sequence as
    all the messages' elements back to back with ``lengths[leaf]`` saying how many each has."""

    def __init__(self, store: Any, typename: str) -> None:
        self.typename = typename
        self.leaves = leaves(store, typename)
        self._row = fixed_row(self.leaves)
        self._fixed = self.leaves[:len(self._row.names or ()) - 1]
        self._tail = self.leaves[len(self._fixed):]

    def serialize(self, n: int, values: Mapping[str, Any],
                  lengths: Mapping[str, np.ndarray] | None = None) -> list[memoryview]:
        """The CDR bytes (header included) of ``n`` messages, views of one buffer."""
        row = np.zeros(n, self._row)
        row["header"] = _HEADER
        for leaf in self._fixed:
            row[leaf.name] = values[leaf.name]
        fixed = row.view(np.uint8).reshape(n, self._row.itemsize)
        if not self._tail:
            buffer, step = fixed.reshape(-1), self._row.itemsize
            view = memoryview(buffer)  # type: ignore[arg-type]  # a numpy array exports its buffer
            return [view[i * step:(i + 1) * step] for i in range(n)]
        # Past the first sequence a leaf's offset is each message's own (an array [n]).
        lengths = lengths or {}
        pos: Any = self._row.itemsize - 4
        placed: list[tuple[Leaf, Any, Any, np.ndarray | None]] = []  # leaf, length at, data at, lengths
        for leaf in self._tail:
            size = leaf.dtype.itemsize
            if leaf.sequence:
                count = np.asarray(lengths[leaf.name], np.int64).reshape(n)
                pos = _aligned(pos, 4)
                at_length = pos
                pos = pos + 4
                if size > 1:
                    # rosbags aligns a sequence's elements only when there are any.
                    pos = np.where(count > 0, _aligned(pos, size), pos)
                placed.append((leaf, at_length, pos, count))
                pos = pos + count * size
            else:
                pos = _aligned(pos, size)
                placed.append((leaf, None, pos, None))
                pos = pos + leaf.count * size
        # Each message's body starts on a multiple of 8 in the buffer, so that every element
        # (aligned from its body's start) is an element of the buffer viewed as its type: the
        # sequences are copied a value, not a byte, at a time.
        sizes = 4 + np.broadcast_to(pos, (n,))
        start = np.full(n + 1, 4, np.int64)
        np.cumsum((sizes + 7) & -8, out=start[1:])
        start[1:] += 4
        buffer = np.zeros(int(start[-1]) + 4, np.uint8)
        _scatter(buffer, start[:-1], fixed)
        first = start[:-1] + 4  # each message's body
        for leaf, at_length, at_data, run in placed:
            items = buffer.view(leaf.dtype)
            if run is None:
                block = np.empty((n, leaf.count), leaf.dtype)
                block[:] = np.asarray(values[leaf.name]).reshape(-1, leaf.count)
                _scatter(items, (first + at_data) // leaf.dtype.itemsize, block)
            else:
                _scatter(buffer.view("<u4"), (first + at_length) // 4, run.astype("<u4").reshape(n, 1))
                data = np.asarray(values[leaf.name]).astype(leaf.dtype).reshape(-1)
                if data.shape[0] != int(run.sum()):
                    raise ValueError(f"{self.typename}.{leaf.name}: {data.shape[0]} elements, lengths say "
                                     f"{int(run.sum())}")
                _scatter_runs(items, (first + at_data) // leaf.dtype.itemsize, run, data)
        view = memoryview(buffer)  # type: ignore[arg-type]
        begin, end = start[:-1].tolist(), (start[:-1] + sizes).tolist()
        return [view[begin[i]:end[i]] for i in range(n)]


def _aligned(pos: Any, size: int) -> Any:
    """``pos`` (a number or an array) rounded up to where CDR puts an element of ``size`` bytes."""
    align = min(size, 8)
    return (pos + align - 1) & -align


def _scatter(buffer: np.ndarray, at: Any, block: np.ndarray) -> None:
    """Row ``i`` of ``block`` into ``buffer`` from ``at[i]`` (elements of the buffer's type)."""
    buffer[np.asarray(at, np.int64).reshape(-1, 1) + np.arange(block.shape[1])] = block


def _scatter_runs(buffer: np.ndarray, at: np.ndarray, run: np.ndarray, data: np.ndarray) -> None:
    """``data`` into ``buffer`` as consecutive runs, run ``i`` (``run[i]`` elements) from ``at[i]``."""
    if data.shape[0] == 0:
        return
    run_start = np.cumsum(run) - run
    buffer[np.repeat(at - run_start, run) + np.arange(data.shape[0])] = data
