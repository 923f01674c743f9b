"""The bag writer: its packed message records and chunk indexes give the very bytes rosbags'
own writer gives, and what it writes reads back."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import Reader, StoragePlugin, Writer

from aita_allocators import graph as topics
from aita_sim.recording.bag import BAG_FORMAT, BAG_FORMAT_KEY, BagWriter, offered_qos, set_ros_distro, typestore


def _messages(seed: int) -> list[tuple[str, int, bytes]]:
    """Enough messages, of random sizes on a few topics, to close several 1 MiB chunks."""
    rng = np.random.default_rng(seed)
    names = [topics.CLOCK, topics.DEMAND_SUPPLY, topics.status_topic(0), topics.status_topic(3)]
    out = []
    stamp = 0
    for _ in range(6000):
        stamp += int(rng.integers(0, 3)) * 100_000_000  # several messages share a stamp, as in a step
        size = int(rng.integers(4, 1200))
        out.append((names[int(rng.integers(len(names)))], stamp, rng.integers(0, 256, size, np.uint8).tobytes()))
    return out


@pytest.mark.parametrize("batches", [False, True])
def test_the_bag_is_byte_for_byte_what_rosbags_writes(tmp_path: Path, batches: bool) -> None:
    recorded = topics.recorded_topics(4, False)
    messages = _messages(7)
    # The same folder name: the .mcap's own copy of the metadata names its file.
    (tmp_path / "ours").mkdir()
    (tmp_path / "theirs").mkdir()
    with BagWriter(tmp_path / "ours" / "bag", recorded) as ours:
        if batches:  # batches of 1 to 400 messages, some across a chunk's end
            sizes = np.random.default_rng(1).integers(1, 400, len(messages))
            start = 0
            for size in sizes:
                ours.write_many(messages[start:start + size])
                start += size
            assert start >= len(messages)
        else:
            for topic, stamp, data in messages:
                ours.write(topic, stamp, data)
    store = typestore()
    with Writer(tmp_path / "theirs" / "bag", version=9, storage_plugin=StoragePlugin.MCAP) as theirs:
        theirs.set_custom_data(BAG_FORMAT_KEY, BAG_FORMAT)
        connections = {topic: theirs.add_connection(topic, msgtype, typestore=store,
                                                    offered_qos_profiles=[offered_qos(topic)])
                       for topic, msgtype in recorded.items()}
        for topic, stamp, data in messages:
            theirs.write(connections[topic], stamp, data)
    set_ros_distro(tmp_path / "theirs" / "bag")
    mine, reference = ((tmp_path / who / "bag" / "bag.mcap").read_bytes() for who in ("ours", "theirs"))
    assert len(mine) > 3 * 2**20 and mine == reference
    assert (tmp_path / "ours" / "bag" / "metadata.yaml").read_text() == \
        (tmp_path / "theirs" / "bag" / "metadata.yaml").read_text()
    with Reader(tmp_path / "ours" / "bag") as reader:
        back = [(c.topic, t, bytes(raw)) for c, t, raw in reader.messages()]
    assert sorted(back, key=lambda m: m[1]) == sorted(messages, key=lambda m: m[1])
