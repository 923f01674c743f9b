"""Columnar CDR: every message of a batch is the bytes rosbags' own serializer makes of it,
for random values and sequence lengths (empty ones too) of the types the bags carry."""
from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aita_sim.recording.cdr import _store
from aita_sim.recording.cdr_columns import ColumnReader, ColumnSerializer, Leaf, UnsupportedLayout, leaves

# Types of the bags (the per-step ones, the statuses) and two with sequences of every element
# size after shorter ones (the alignment that an empty sequence skips).
TYPES = ["rosgraph_msgs/msg/Clock", "aita_msgs/msg/DemandSupply", "aita_msgs/msg/RadioStats",
         "aita_msgs/msg/RobotStatus", "aita_msgs/msg/StatusRows", "aita_msgs/msg/WorldSnapshot"]


def _random(leaf: Leaf, size: int, rng: np.random.Generator, boolean: bool) -> np.ndarray:
    """``size`` random values of a leaf's type, its whole range (a bool's: 0 and 1, as rosbags
    packs them)."""
    if leaf.dtype.kind == "f":
        return rng.standard_normal(size).astype(leaf.dtype) * 1e3
    info = np.iinfo(leaf.dtype)
    high = 2 if boolean else int(info.max) + 1
    return rng.integers(int(info.min) if high > 2 else 0, high, size, dtype=np.int64).astype(leaf.dtype)


def _message(store: Any, typename: str, values: dict[str, Any], prefix: str = "") -> Any:
    """The typestore's message of one message's leaf values."""
    kwargs = {}
    for name, (kind, detail) in store.fielddefs[typename][1]:
        path = prefix + name
        if kind == 2:
            kwargs[name] = _message(store, detail, values, path + ".")
        elif kind == 1:
            value = values[path]
            kwargs[name] = bool(value) if detail[0] == "bool" else value.item()
        elif kind == 3 and detail[0][1][0] == "bool" or kind == 4 and detail[0][1][0] == "bool":
            kwargs[name] = values[path].astype(bool)
        else:
            kwargs[name] = values[path]
    return store.types[typename](**kwargs)


@pytest.fixture(scope="module")
def store() -> Any:
    return _store()


def _bools(store: Any, typename: str, prefix: str = "") -> set[str]:
    """The leaves of a type that are bools (or arrays and sequences of them)."""
    out = set()
    for name, (kind, detail) in store.fielddefs[typename][1]:
        if kind == 2:
            out |= _bools(store, detail, prefix + name + ".")
        elif (detail[0] if kind == 1 else detail[0][1][0]) == "bool":
            out.add(prefix + name)
    return out


@settings(max_examples=25, deadline=None)
@given(typename=st.sampled_from(TYPES), n=st.integers(1, 12), seed=st.integers(0, 2**32 - 1),
       longest=st.sampled_from([0, 1, 3, 9]))
def test_each_message_is_rosbags_bytes(store: Any, typename: str, n: int, seed: int, longest: int) -> None:
    rng = np.random.default_rng(seed)
    layout = ColumnSerializer(store, typename)
    bools = _bools(store, typename)
    columns: dict[str, np.ndarray] = {}
    lengths: dict[str, np.ndarray] = {}
    for leaf in layout.leaves:
        if leaf.sequence:
            lengths[leaf.name] = rng.integers(0, longest + 1, n)
            columns[leaf.name] = _random(leaf, int(lengths[leaf.name].sum()), rng, leaf.name in bools)
        else:
            values = _random(leaf, n * leaf.count, rng, leaf.name in bools).reshape(n, leaf.count)
            columns[leaf.name] = values.squeeze(1) if leaf.count == 1 else values
    written = layout.serialize(n, columns, lengths)
    assert len(written) == n
    starts = {name: np.concatenate([[0], np.cumsum(count)]) for name, count in lengths.items()}
    for i, data in enumerate(written):
        one = {name: (values[starts[name][i]:starts[name][i + 1]] if name in lengths else values[i])
               for name, values in columns.items()}
        assert bytes(data) == bytes(store.serialize_cdr(_message(store, typename, one), typename))


def test_one_value_serves_every_message_and_a_wrong_length_names_the_field(store: Any) -> None:
    layout = ColumnSerializer(store, "aita_msgs/msg/RadioStats")
    written = layout.serialize(3, {"step": [1, 2, 3], "seal": np.zeros(32, np.uint8), "sent": 5, "lost": 0,
                                   "out_of_range": 0, "dropped_capacity": 0, "delivered": 7})
    assert len({bytes(data)[8:] for data in written}) == 1  # past the step all three agree
    rows = ColumnSerializer(store, "aita_msgs/msg/StatusRows")
    columns = {leaf.name: np.zeros(2) for leaf in rows.leaves}
    with pytest.raises(ValueError, match="StatusRows.robot_id: 2 elements, lengths say 3"):
        rows.serialize(1, columns, {leaf.name: np.array([3]) for leaf in rows.leaves})


def test_strings_are_refused_when_the_layout_is_made(store: Any) -> None:
    with pytest.raises(UnsupportedLayout, match="string"):
        leaves(store, "std_msgs/msg/String")


@settings(max_examples=15, deadline=None)
@given(typename=st.sampled_from(TYPES), n=st.integers(1, 12), seed=st.integers(0, 2**32 - 1))
def test_the_reader_gives_back_each_fixed_field_of_rosbags_bytes(store: Any, typename: str, n: int, seed: int) -> None:
    """Messages rosbags serialised (sequences of random lengths after the fixed fields) read
    back as columns: every field before the first sequence, every message."""
    rng = np.random.default_rng(seed)
    flat, bools = leaves(store, typename), _bools(store, typename)
    reader = ColumnReader(store, typename)
    fixed = (reader.row.names or ())[1:]
    assert list(fixed) == [leaf.name for leaf in flat[:len(fixed)]]
    assert not any(leaf.sequence for leaf in flat[:len(fixed)])
    messages, expected = [], []
    for _ in range(n):
        values = {leaf.name: _random(leaf, int(rng.integers(0, 4)) if leaf.sequence else leaf.count, rng,
                                     leaf.name in bools) for leaf in flat}
        values = {name: (v if next(leaf for leaf in flat if leaf.name == name).sequence or v.shape[0] > 1 else v[0])
                  for name, v in values.items()}
        messages.append(bytes(store.serialize_cdr(_message(store, typename, values), typename)))
        expected.append(values)
    rows = reader.read(messages)
    for name in fixed:
        wanted = np.array([values[name] for values in expected]).reshape(rows[name].shape)
        np.testing.assert_array_equal(rows[name], wanted)


def test_the_reader_refuses_short_and_big_endian_messages(store: Any) -> None:
    reader = ColumnReader(store, "aita_msgs/msg/RadioStats")
    size = reader.row.itemsize
    good = bytes([0, 1, 0, 0]) + bytes(size - 4)
    assert reader.read([good, good]).shape == (2,)
    with pytest.raises(ValueError, match="shorter than"):
        reader.read([good, good[:-1]])
    with pytest.raises(ValueError, match="little-endian"):
        reader.read([bytes([0, 0, 0, 0]) + bytes(size - 4)])
