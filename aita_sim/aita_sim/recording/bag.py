"""Write a run as a rosbag2 folder (metadata.yaml + one .mcap), the format ``ros2 bag`` reads.

Messages arrive already serialised (CDR bytes from the real ROS message classes, or raw
from an rclpy subscription), so both engines write byte-identical payloads. The schema of
each topic is its .msg text with dependencies, as rosbag2 stores it.
"""
from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from rosbags.interfaces import Connection, Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin, Writer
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
             "DemandSupply", "WorldSnapshot", "WorldStep", "NestReady", "RecorderReady")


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


class BagWriter:
    """A context manager writing serialised messages to a rosbag2 MCAP folder."""

    def __init__(self, path: Path, topics: Mapping[str, str]) -> None:
        self.path = Path(path)
        self._store = typestore()
        self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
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

    def write(self, topic: str, stamp_ns: int, data: bytes) -> None:
        """Append one serialised message."""
        self._writer.write(self._connections[topic], stamp_ns, data)
        self.count += 1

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
