"""Status tables read straight from and written straight to CDR bytes: every leaf as rclpy
reads it, over random messages (empty tables and empty gossip too), what is written read back by
rclpy as the message, and bytes that are no such message refused."""
from __future__ import annotations

from dataclasses import fields

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from aita_allocators.ros import status_rows
from aita_allocators.ros.cdr_bytes import CdrReader, CdrWriter, MalformedCdr
from aita_allocators.ros.status_rows import MalformedRows, RowsReader, RowsWriter
from aita_msgs.msg import RadioDelivery, RobotStatuses, StatusRows


def random_rows(rng: np.random.Generator) -> StatusRows:
    """A StatusRows message of random size and content (rows with and without gossip)."""
    r = int(rng.choice([0, 1, 3, 17]))
    count = rng.integers(0, 6, r) * rng.integers(0, 2, r)
    k = int(count.sum())
    msg = StatusRows()
    msg.robot_id = rng.integers(0, 65535, r).astype(np.uint16)
    msg.live, msg.go_home, msg.carrying = ([bool(v) for v in rng.integers(0, 2, r)] for _ in range(3))
    msg.task = rng.integers(-1, 3, r).astype(np.int8)
    msg.state = rng.integers(0, 4, r).astype(np.uint8)
    msg.x, msg.y, msg.theta = (rng.normal(0, 5, r) for _ in range(3))
    msg.work_done = rng.integers(0, 2**32, 3 * r, dtype=np.uint64).astype(np.uint32)
    msg.demand_belief = rng.normal(0, 50, 3 * r)
    msg.allocator_data = rng.normal(0, 1, 4 * r)
    msg.known_count = count.astype(np.uint16)
    msg.known_ids = rng.integers(0, 65535, k).astype(np.uint16)
    msg.known_tasks = rng.integers(-1, 3, k).astype(np.int8)
    msg.known_states = rng.integers(0, 4, k).astype(np.uint8)
    msg.known_work = rng.integers(0, 2**32, 3 * k, dtype=np.uint64).astype(np.uint32)
    msg.known_heard_step = rng.integers(0, 2**32, k, dtype=np.uint64).astype(np.uint32)
    return msg


def messages(seed: int) -> list[object]:
    rng = np.random.default_rng(seed)
    out: list[object] = []
    for _ in range(40):
        out.append(RobotStatuses(step=int(rng.integers(0, 2**32)), statuses=random_rows(rng)))
        delivery = RadioDelivery(step=int(rng.integers(0, 2**32)), statuses=random_rows(rng))
        delivery.packet = rng.integers(-1, 30, int(rng.choice([0, 2, 5]))).astype(np.int16)
        out.append(delivery)
    return out


def plain(value: object) -> list[object]:
    return np.asarray(value).reshape(-1).tolist()


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_every_leaf_reads_as_rclpy_reads_it(seed: int) -> None:
    readers = {RobotStatuses: CdrReader(RobotStatuses), RadioDelivery: CdrReader(RadioDelivery)}
    for msg in messages(seed):
        data = serialize_message(msg)
        leaves = readers[type(msg)].read(data)
        theirs = deserialize_message(data, type(msg))
        for name, value in leaves.items():
            owner = theirs
            for part in name.split("."):
                owner = getattr(owner, part)
            assert plain(value) == plain(owner), name


@pytest.mark.parametrize("seed", [3, 4])
def test_the_rows_read_from_bytes_are_the_table_of_the_message(seed: int) -> None:
    readers = {RobotStatuses: RowsReader(RobotStatuses), RadioDelivery: RowsReader(RadioDelivery)}
    for msg in messages(seed):
        data = serialize_message(msg)
        leaves, table = readers[type(msg)].read(data)
        expected = status_rows.table_of(deserialize_message(data, type(msg)).statuses)
        assert int(leaves["step"][0]) == msg.step
        for field in fields(table):
            ours, theirs = getattr(table, field.name), getattr(expected, field.name)
            assert ours.dtype == theirs.dtype and np.array_equal(ours, theirs), field.name


def test_bytes_that_are_no_such_message_are_refused() -> None:
    reader = RowsReader(RobotStatuses)
    msg = messages(5)[0]
    data = serialize_message(msg)
    for cut in (3, 10, 40, len(data) // 2, len(data) - 1):
        with pytest.raises(MalformedRows):
            reader.read(data[:cut])
    with pytest.raises(MalformedRows, match="little-endian"):
        reader.read(b"\x00\x00" + data[2:])  # big-endian CDR
    huge = bytearray(data)
    huge[4 + 36:4 + 40] = (2**31).to_bytes(4, "little")  # robot_id's length: more than the bytes hold
    with pytest.raises(MalformedRows, match="do not fit"):
        reader.read(bytes(huge))
    # Lengths that disagree are no table, as with rclpy's reading.
    msg.statuses.task = np.zeros(len(msg.statuses.robot_id) + 1, np.int8)
    with pytest.raises(MalformedRows, match="different lengths"):
        reader.read(serialize_message(msg))
    with pytest.raises(MalformedCdr):
        CdrReader(RobotStatuses).read(data[:5])


@pytest.mark.parametrize("seed", [6, 7])
def test_what_the_writer_writes_reads_back_with_rclpy_as_the_message(seed: int) -> None:
    readers = {RobotStatuses: CdrReader(RobotStatuses), RadioDelivery: CdrReader(RadioDelivery)}
    writers = {RobotStatuses: CdrWriter(RobotStatuses), RadioDelivery: CdrWriter(RadioDelivery)}
    for msg in messages(seed):
        data = serialize_message(msg)
        ours = writers[type(msg)].write(readers[type(msg)].read(data))
        back = deserialize_message(ours, type(msg))
        for leaf in readers[type(msg)].leaves:
            mine, theirs = back, msg
            for part in leaf.name.split("."):
                mine, theirs = getattr(mine, part), getattr(theirs, part)
            assert plain(mine) == plain(theirs), leaf.name
        assert len(ours) <= len(data) + 3  # the same layout (rclpy may pad the end to 4 bytes)


def test_a_table_written_as_bytes_is_the_message_of_the_table(status_batch) -> None:
    _, _, _, rows = status_batch(4, 9, 1)
    data = RowsWriter(RadioDelivery).write(rows, step=12, packet=np.array([0, -1, 2, 3], np.int16))
    msg = deserialize_message(data, RadioDelivery)
    assert msg.step == 12 and list(msg.packet) == [0, -1, 2, 3] and bytes(msg.seal) == bytes(32)
    for field in fields(rows):
        assert np.array_equal(getattr(status_rows.table_of(msg.statuses), field.name), getattr(rows, field.name))
