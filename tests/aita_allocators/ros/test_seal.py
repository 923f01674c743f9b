"""The run's seal: a message is heard only with the run's key, unaltered, on its own topic,
once; the seal sits where the raw paths expect it in every sealed type."""
from __future__ import annotations

import stat
from pathlib import Path

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

import aita_msgs.msg as msgs
from aita_allocators import graph
from aita_allocators.ros import seal
from aita_allocators.ros.pinning import read_rejections, rejections_of, write_rejections
from aita_allocators.ros.validate import Rejections
from aita_msgs.srv import Report

KEY = bytes(range(32))


def sealed_types() -> list[type]:
    return [getattr(msgs, name) for name in dir(msgs)
            if isinstance(getattr(msgs, name), type) and "seal" in getattr(msgs, name).get_fields_and_field_types()]


def statuses(step: int = 3) -> bytes:
    return serialize_message(msgs.RobotStatuses(step=step, statuses=msgs.StatusRows(robot_id=[1], task=[2])))


def test_every_message_of_the_data_plane_is_sealed() -> None:
    names = {t.__name__ for t in sealed_types()}
    assert names == {"WorldSensing", "RobotStatuses", "RadioDelivery", "WorldSnapshot", "DemandSupply",
                     "RadioStats", "WorldStep", "NestReady", "RecorderReady", "RobotsReady", "RadioReady"}


@pytest.mark.parametrize("msg_type", sealed_types(), ids=lambda t: t.__name__)
def test_the_seal_follows_the_step_in_every_sealed_type(msg_type: type) -> None:
    msg = msg_type(step=0x01020304)
    msg.seal = np.arange(32, dtype=np.uint8)
    data = serialize_message(msg)
    assert data[4:8] == bytes([4, 3, 2, 1])
    assert data[seal.SEAL_START:seal.SEAL_END] == bytes(range(32))


def test_a_sealed_message_is_heard_once() -> None:
    data = seal.Sealer(KEY).seal(graph.STATUSES, statuses())
    opener = seal.Opener(KEY)
    assert opener.problem(graph.STATUSES, data) is None
    assert "replayed" in (opener.problem(graph.STATUSES, data) or "")


def test_altered_foreign_or_misdirected_messages_are_refused() -> None:
    sealer = seal.Sealer(KEY)
    data = sealer.seal(graph.STATUSES, statuses())
    altered = bytearray(data)
    altered[-1] ^= 1
    assert "not from this run" in (seal.Opener(KEY).problem(graph.STATUSES, bytes(altered)) or "")
    assert "not from this run" in (seal.Opener(bytes(32)).problem(graph.STATUSES, data) or "")
    assert "not from this run" in (seal.Opener(KEY).problem(graph.DELIVERY, data) or "")
    assert "not from this run" in (seal.Opener(KEY).problem(graph.STATUSES, statuses()) or "")  # unsealed
    assert "too short" in (seal.Opener(KEY).problem(graph.STATUSES, b"\0" * 12) or "")


def test_each_sender_counts_on_and_a_receiver_hears_several_senders() -> None:
    a, b = seal.Sealer(KEY), seal.Sealer(KEY)
    opener = seal.Opener(KEY)
    first_a, first_b, second_a = (a.seal(graph.STATUSES, statuses()), b.seal(graph.STATUSES, statuses()),
                                  a.seal(graph.STATUSES, statuses()))
    assert [opener.problem(graph.STATUSES, d) for d in (first_a, first_b, second_a)] == [None, None, None]
    assert opener.problem(graph.STATUSES, first_a) is not None  # older than the last heard from a


def test_unsealed_zeroes_only_the_seal() -> None:
    raw = statuses()
    data = seal.Sealer(KEY).seal(graph.STATUSES, raw)
    assert data != raw and seal.unsealed(data) == raw


def test_service_messages_are_sealed_over_their_fields_and_survive_the_wire() -> None:
    request = Report.Request(step=5, robot_id=2, task=1, state=3, carrying=True)
    request.potentials = np.array([1, 2, 3], np.uint8)
    request.work_done = np.array([4, 5, 6], np.uint32)
    seal.Sealer(KEY).seal_message(graph.REPORT_SERVICE, request)
    received = deserialize_message(serialize_message(request), Report.Request)
    opener = seal.Opener(KEY)
    assert opener.message_problem(graph.REPORT_SERVICE, received) is None
    assert "replayed" in (opener.message_problem(graph.REPORT_SERVICE, received) or "")
    received.task = 2
    assert "not from this run" in (seal.Opener(KEY).message_problem(graph.REPORT_SERVICE, received) or "")
    forged = Report.Request(step=5, robot_id=2)
    assert "not from this run" in (seal.Opener(KEY).message_problem(graph.REPORT_SERVICE, forged) or "")


def test_the_run_key_is_private_to_its_owner_and_missing_keys_say_so(tmp_path: Path) -> None:
    path = seal.create_run_key(tmp_path)
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert seal.load_run_key(tmp_path / "config.yaml") == path.read_bytes() and len(path.read_bytes()) == 32
    assert seal.create_run_key(tmp_path).read_bytes() != KEY
    with pytest.raises(seal.SealError, match="aita run"):
        seal.load_run_key(tmp_path / "elsewhere" / "config.yaml")
    path.write_bytes(b"short")
    with pytest.raises(seal.SealError, match="not a run key"):
        seal.load_run_key(tmp_path / "config.yaml")


class _Logger:
    def warn(self, text: str) -> None:
        pass


def test_dropped_messages_are_summed_per_topic_over_the_processes(tmp_path: Path) -> None:
    world, robots = Rejections(_Logger()), Rejections(_Logger())
    world.drop(graph.STATUSES, "seal does not check")
    world.drop(graph.STATUSES, "replayed")
    robots.drop(graph.SENSING, "seal does not check")

    class Node:
        rejected = world

    class Host:
        rejected = Rejections(_Logger())
        group = type("Group", (), {"rejected": robots})()

    counts = rejections_of([Node(), Host()])
    assert counts == {graph.STATUSES: 2, graph.SENSING: 1}
    write_rejections(tmp_path / "config.yaml", "world", counts)
    (tmp_path / "rejected" / "broken-1.json").write_text("{")  # a process killed mid-write
    write_rejections(tmp_path / "config.yaml", "other", rejections_of([Node()]))
    assert read_rejections(tmp_path) == {graph.SENSING: 1, graph.STATUSES: 4}
    assert read_rejections(tmp_path / "nothing") == {}


def test_a_message_of_odd_length_is_sealed_as_whole_words_the_wire_keeps() -> None:
    """The middleware pads a payload to 4-byte words: a seal over the unpadded bytes would
    not check on arrival, so the sealer pads first (CDR readers ignore the trailing zeros)."""
    raw = serialize_message(msgs.RobotsReady(pid=7, robots=[0, 1, 2]))
    assert len(raw) % 4
    data = seal.Sealer(KEY).seal(graph.ROBOTS_READY, raw)
    assert len(data) % 4 == 0 and data[len(raw):] == bytes(len(data) - len(raw))
    assert seal.Opener(KEY).problem(graph.ROBOTS_READY, data) is None
    assert list(deserialize_message(seal.unsealed(data), msgs.RobotsReady).robots) == [0, 1, 2]
