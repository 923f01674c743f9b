"""The world's sensing as bytes: rclpy reads what the writer writes as the message it was
written from, and the reader reads rclpy's bytes (byte equality is not asked: Fast CDR leaves
its padding bytes as they were in memory)."""
from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from aita_allocators.ros.sensing_bytes import MalformedSensing, SensingReader, SensingWriter
from aita_msgs.msg import WorldSensing


def _arrays(seed: int, n: int):
    rng = np.random.default_rng(seed)
    return dict(live=rng.random(n) < 0.8, carrying=rng.random(n) < 0.3, area=rng.integers(0, 4, n).astype(np.uint8),
                pose=rng.uniform(-5, 5, (n, 2)), heading=rng.uniform(-3.2, 3.2, n),
                work=rng.integers(0, 2**31, (n, 3)).astype(np.uint32))


def _message(step: int, stamp_ns: int, nest_down: bool, a) -> WorldSensing:
    msg = WorldSensing(step=step, nest_down=nest_down)
    msg.stamp.sec, msg.stamp.nanosec = stamp_ns // 1_000_000_000, stamp_ns % 1_000_000_000
    msg.live, msg.carrying, msg.area = a["live"].tolist(), a["carrying"].tolist(), a["area"].tolist()
    msg.x, msg.y, msg.theta = a["pose"][:, 0], a["pose"][:, 1], a["heading"]
    msg.work_done = a["work"].ravel()
    return msg


@pytest.mark.parametrize("n", [0, 1, 3, 40, 101])
def test_rclpy_reads_what_the_writer_writes_and_the_reader_reads_rclpy(n: int) -> None:
    for seed in range(3):
        a = _arrays(seed, n)
        step, stamp, down = 1000 + seed, 123_456_789_012 + seed, bool(seed % 2)
        written = SensingWriter().write(step, stamp, down, a["live"], a["carrying"], a["area"], a["pose"],
                                        a["heading"], a["work"])
        expected = _message(step, stamp, down, a)
        assert deserialize_message(written, WorldSensing) == expected
        got = SensingReader().read(bytes(serialize_message(expected)))
        assert (got.step, got.nest_down) == (step, down)
        np.testing.assert_array_equal(got.live.astype(bool), a["live"])
        np.testing.assert_array_equal(got.carrying.astype(bool), a["carrying"])
        np.testing.assert_array_equal(got.area, a["area"])
        np.testing.assert_array_equal(np.stack([got.x, got.y], axis=1), a["pose"])
        np.testing.assert_array_equal(got.theta, a["heading"])
        np.testing.assert_array_equal(got.work_done.reshape(-1, 3), a["work"])


def test_bytes_cut_short_are_refused_in_one_line() -> None:
    a = _arrays(0, 5)
    written = SensingWriter().write(3, 0, False, a["live"], a["carrying"], a["area"], a["pose"], a["heading"],
                                    a["work"])
    with pytest.raises(MalformedSensing, match="cut short|do not fit"):
        SensingReader().read(written[:-20])


def test_a_sensing_not_of_the_roster_is_named_not_read() -> None:
    a = _arrays(1, 6)
    written = SensingWriter().write(3, 0, False, a["live"], a["carrying"], a["area"], a["pose"], a["heading"],
                                    a["work"])
    reader = SensingReader()
    assert reader.checked(written, 6).step == 3
    assert "wrong length" in reader.checked(written, 7)
    assert "malformed CDR" in reader.checked(written[:30], 6)
