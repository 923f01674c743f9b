"""Write a run as a rosbag2 folder (metadata.yaml + one .mcap), the format ``ros2 bag`` reads.

Messages arrive already serialised (CDR bytes from the real ROS message classes, or raw
from an rclpy subscription), so both engines write byte-identical payloads. The schema of
each topic is its .msg text with dependencies, as rosbag2 stores it.
"""
from __future__ import annotations

import struct
from collections import defaultdict
from collections.abc import Iterable, Mapping, Sequence
from io import BytesIO
from pathlib import Path

import numpy as np
from rosbags.interfaces import Connection, Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.storage_mcap import McapWriter, PendingChunk, write_record, write_string
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

# The layout of the messages a bag holds: 4 since snapshots count activity changes and task
# switches apart, 3 since the run's messages carry a seal after their
# step, 2 since robot statuses carry ``live`` and ``go_home`` (bags without the key are
# format 1). Written in metadata.yaml's custom_data.
BAG_FORMAT = "4"
BAG_FORMAT_KEY = "aita_bag_format"
ROS_DISTRO = "jazzy"

MSG_NAMES = ("Assignment", "RobotStatus", "StatusRows", "RobotStatuses", "WorldSensing", "RadioDelivery", "RadioStats",
             "DemandSupply", "WorldSnapshot", "WorldStep", "NestReady", "RecorderReady",
             "RobotsReady", "RadioReady")


def _msg_dir() -> Path:
    try:
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory("aita_msgs")) / "msg"
    except Exception:  # noqa: BLE001 - no ament index: use the checkout's sources
        return Path(__file__).resolve().parents[3] / "aita_msgs" / "msg"


def typestore() -> Typestore:
    """ROS 2 Jazzy's standard types plus aita_msgs, read from their .msg files."""
    store = get_typestore(Stores.ROS2_JAZZY)
    folder = _msg_dir()
    types = {}
    for name in MSG_NAMES:
        types.update(get_types_from_msg((folder / f"{name}.msg").read_text(), f"aita_msgs/msg/{name}"))
    store.register(types)
    return store


# An MCAP message record: opcode 0x05, record length, then channel id, sequence (0, as
# rosbags writes it), log time and publish time, then the payload.
_MESSAGE_RECORD = struct.Struct("<BQHIQQ")
_MESSAGE_FIELDS = _MESSAGE_RECORD.size - 9
_CHUNK_BYTES = 2**20  # rosbags' chunk size


class _McapStorage(McapWriter):
    """rosbags' MCAP storage, each message record packed at once: rosbags builds it in a
    BytesIO of five writes and copies it (~3 us a message; a recorded step writes seven or more
    messages). The bytes are rosbags' own (a test compares whole files)."""

    def write(self, connection: Connection, timestamp: int, data: bytes | memoryview) -> None:
        self.write_many(((connection, timestamp, data),))

    def write_many(self, records: Iterable[tuple[Connection, int, bytes | memoryview]]) -> None:
        """Append messages in order: their records joined and written at once, a chunk closed
        where writing them one by one would close it (its time range kept in locals meanwhile)."""
        chunk = self.chunk
        bio, index, stats = chunk.bio, chunk.msgs, self.channel_stats
        offset = bio.tell()
        lo, hi = chunk.message_start_time, chunk.message_end_time
        pack, head = _MESSAGE_RECORD.pack, _MESSAGE_RECORD.size
        pieces: list[bytes | memoryview] = []
        for connection, timestamp, data in records:
            cid = connection.id
            if timestamp < lo:
                lo = timestamp
            if timestamp > hi:
                hi = timestamp
            stats[cid] += 1
            index[cid].append((timestamp, offset))
            size = len(data)
            pieces.append(pack(0x05, _MESSAGE_FIELDS + size, cid, 0, timestamp, timestamp))
            pieces.append(data)
            offset += head + size
            if offset > _CHUNK_BYTES:
                bio.write(b"".join(pieces))
                pieces = []
                self._close_chunk_at(lo, hi)
                chunk = self.chunk
                bio, index = chunk.bio, chunk.msgs
                offset = bio.tell()
                lo, hi = chunk.message_start_time, chunk.message_end_time
        if pieces:
            bio.write(b"".join(pieces))
        self._note_range(lo, hi)

    def _note_range(self, lo: int, hi: int) -> None:
        """The open chunk's time range is [lo, hi]; the bag's grows to hold it."""
        self.chunk.message_start_time, self.chunk.message_end_time = lo, hi
        self.message_start_time = min(self.message_start_time, lo)
        self.message_end_time = max(self.message_end_time, hi)

    def _close_chunk_at(self, lo: int, hi: int) -> None:
        self._note_range(lo, hi)
        self.close_chunk()

    def close_chunk(self) -> None:
        """rosbags' chunk record, its message indexes packed in one call each (rosbags writes
        two integers a message, one at a time: as much again as writing the messages)."""
        chunk = self.chunk
        rec = BytesIO()
        rec.write(struct.pack("<QQQI", chunk.message_start_time, chunk.message_end_time, chunk.bio.tell(), 0))
        compressed = self.compressor(chunk.bio.getvalue())
        write_string(rec, self.compression)
        rec.write(struct.pack("<Q", len(compressed)))
        rec.write(compressed)
        chunk_start = self.bio.tell()
        write_record(self.bio, 0x06, rec)
        chunk_end = self.bio.tell()
        offsets: list[tuple[int, int]] = []
        for cid, msgs in chunk.msgs.items():
            offsets.append((cid, self.bio.tell()))
            index = np.asarray(msgs, np.uint64).tobytes()
            self.bio.write(struct.pack("<BQHI", 0x07, 6 + len(index), cid, len(index)))
            self.bio.write(index)
        rec = BytesIO()
        rec.write(struct.pack("<QQQQI", chunk.message_start_time, chunk.message_end_time, chunk_start,
                              chunk_end - chunk_start, len(offsets) * 10))
        for cid, offset in offsets:
            rec.write(struct.pack("<HQ", cid, offset))
        rec.write(struct.pack("<Q", self.bio.tell() - chunk_end))
        write_string(rec, self.compression)
        rec.write(struct.pack("<QQ", len(compressed), chunk.bio.tell()))
        self.chunks.append(rec)
        self.chunk = PendingChunk(2**63 - 1, 0, BytesIO(), defaultdict(list))


class _Writer(Writer):
    """rosbags' rosbag2 writer on :class:`_McapStorage`, without its per-message bookkeeping
    (a list search for the connection, a count and the time range: the storage keeps the same
    counts and range, taken over when the bag closes)."""

    STORAGE_PLUGINS = {**Writer.STORAGE_PLUGINS, StoragePlugin.MCAP: _McapStorage}

    def write(self, connection: Connection, timestamp: int, data: bytes | memoryview) -> None:
        self.write_many([(connection, timestamp, data)])

    def write_many(self, records: Sequence[tuple[Connection, int, bytes | memoryview]]) -> None:
        """Append messages in order (as many :meth:`write` calls would)."""
        assert isinstance(self.storage, _McapStorage)
        self.storage.write_many(records)

    def close(self) -> None:
        storage = self.storage
        assert isinstance(storage, _McapStorage)
        self.counts = dict(storage.channel_stats)
        self.min_timestamp, self.max_timestamp = storage.message_start_time, storage.message_end_time
        super().close()


class BagWriter:
    """A context manager writing serialised messages to a rosbag2 MCAP folder."""

    def __init__(self, path: Path, topics: Mapping[str, str]) -> None:
        self.path = Path(path)
        self._store = typestore()
        self._writer = _Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        self._topics = dict(topics)
        self._connections: dict[str, Connection] = {}
        self.count = 0

    def __enter__(self) -> BagWriter:
        self._writer.set_custom_data(BAG_FORMAT_KEY, BAG_FORMAT)
        self._writer.open()
        for topic, msgtype in self._topics.items():
            self._connections[topic] = self._writer.add_connection(topic, msgtype, typestore=self._store,
                                                                   offered_qos_profiles=[offered_qos(topic)])
        return self

    def write(self, topic: str, stamp_ns: int, data: bytes | memoryview) -> None:
        """Append one serialised message."""
        self._writer.write(self._connections[topic], stamp_ns, data)
        self.count += 1

    def write_many(self, records: Sequence[tuple[str, int, bytes | memoryview]]) -> None:
        """Append serialised messages, each (topic, stamp in ns, bytes), in order."""
        connections = self._connections
        self._writer.write_many([(connections[topic], stamp, data) for topic, stamp, data in records])
        self.count += len(records)

    def __exit__(self, *exc: object) -> None:
        self._writer.close()
        set_ros_distro(self.path)


def bag_format(folder: Path) -> str:
    """The message layout a rosbag2 folder was recorded in ("1" for bags that do not say)."""
    import yaml

    meta = yaml.safe_load((Path(folder) / "metadata.yaml").read_text()) or {}
    custom = (meta.get("rosbag2_bagfile_information") or {}).get("custom_data") or {}
    return str(custom.get(BAG_FORMAT_KEY, "1"))


def offered_qos(topic: str) -> Qos:
    """The rosbag2 QoS record of a recorded topic, as ``ros2 bag record`` would store it."""
    from aita_allocators.graph import recorded_qos

    q = recorded_qos(topic)
    never = QosTime(0, 0)
    return Qos(history=QosHistory.KEEP_LAST, depth=q.depth,
               reliability=QosReliability.RELIABLE if q.reliable else QosReliability.BEST_EFFORT,
               durability=QosDurability.TRANSIENT_LOCAL if q.transient_local else QosDurability.VOLATILE,
               deadline=never, lifespan=never, liveliness=QosLiveliness.AUTOMATIC, liveliness_lease_duration=never,
               avoid_ros_namespace_conventions=False)


def set_ros_distro(folder: Path, distro: str = ROS_DISTRO) -> None:
    """Name the ROS distribution whose message definitions the bag holds (the writer says
    "rosbags"; a bag of this platform is Jazzy's)."""
    meta = Path(folder) / "metadata.yaml"
    text = meta.read_text()
    meta.write_text(text.replace("ros_distro: rosbags", f"ros_distro: {distro}", 1))
