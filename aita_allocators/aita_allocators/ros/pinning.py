"""The nodes' side of publisher pinning (:mod:`aita_allocators.ros.seal`): sealed publishers,
subscriptions that hear only sealed messages of the run, fixed parameters, and the counts of
what each process dropped, written to the run folder for the run's summary."""
from __future__ import annotations

import json
import os
from collections import Counter
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from aita_allocators.ros.seal import Opener, Sealer, unsealed
from aita_allocators.ros.validate import Rejections

REJECTED_DIR = "rejected"


class SealedPublisher:
    """A publisher whose every message carries the run's seal (sent as serialised bytes)."""

    def __init__(self, node: Any, msg_type: Any, topic: str, qos: Any, key: bytes) -> None:
        self.topic = topic
        self.publisher = node.create_publisher(msg_type, topic, qos)
        self.sealer = Sealer(key)

    def publish(self, msg: Any) -> None:
        """Serialise, seal and send one message."""
        from rclpy.serialization import serialize_message

        self.publish_bytes(serialize_message(msg))

    def publish_bytes(self, data: bytes) -> None:
        """Seal and send one message already serialised (its seal zeroed)."""
        self.publisher.publish(self.sealer.seal(self.topic, data))

    def get_subscription_count(self) -> int:
        """Readers matched (as :meth:`rclpy.publisher.Publisher.get_subscription_count`)."""
        return int(self.publisher.get_subscription_count())

    def wait_for_all_acked(self, timeout: Any) -> bool:
        """Block until every reliable reader has acknowledged what was sent."""
        return bool(self.publisher.wait_for_all_acked(timeout))


def subscribe_sealed(node: Any, msg_type: Any, topic: str, callback: Callable[[Any], None], qos: Any, key: bytes,
                     rejected: Rejections, raw: bool = False) -> Any:
    """Subscribe to ``topic``, hearing only the run's sealed messages, each once; ``callback``
    gets the message (``raw``: its bytes, the seal zeroed). Everything else is dropped and
    counted in ``rejected``."""
    from rclpy.serialization import deserialize_message

    opener = Opener(key)

    def on_data(data: bytes) -> None:
        problem = opener.problem(topic, data)
        if problem is not None:
            rejected.drop(topic, problem)
            return
        if raw:
            callback(unsealed(data))
            return
        try:
            msg = deserialize_message(data, msg_type)
        except Exception:  # noqa: BLE001 - sealed but malformed: a bug of ours, not news
            rejected.drop(topic, "malformed CDR")
            return
        callback(msg)

    return node.create_subscription(msg_type, topic, on_data, qos, raw=True)


def fix_parameters(node: Any, rejected: Rejections) -> None:
    """Refuse every later parameter change: a node's parameters are the run's config, and any
    process on the domain could call its set_parameters service. Call after declaring them."""
    from rcl_interfaces.msg import SetParametersResult

    def refuse(parameters: list[Any]) -> SetParametersResult:
        rejected.drop(f"/{node.get_name()}/set_parameters", "parameters are fixed for the run")
        return SetParametersResult(successful=False, reason="parameters are fixed for the run")

    node.add_on_set_parameters_callback(refuse)


def rejections_of(objects: Iterable[Any]) -> Counter[str]:
    """Dropped messages per topic of a process's nodes (and of a robot group they belong to)."""
    total: Counter[str] = Counter()
    seen: set[int] = set()
    for obj in objects:
        for owner in (obj, getattr(obj, "group", None)):
            rejected = getattr(owner, "rejected", None)
            if isinstance(rejected, Rejections) and id(rejected) not in seen:
                seen.add(id(rejected))
                total.update(rejected.by_topic)
    return total


def write_rejections(config_file: str | Path, process: str, counts: Counter[str]) -> None:
    """Leave this process's counts in the run folder (``rejected/PROCESS-PID.json``)."""
    folder = Path(config_file).parent / REJECTED_DIR
    folder.mkdir(exist_ok=True)
    (folder / f"{process}-{os.getpid()}.json").write_text(json.dumps(dict(sorted(counts.items()))))


def read_rejections(run: Path) -> dict[str, int]:
    """The run's dropped messages per topic, summed over its processes."""
    total: Counter[str] = Counter()
    for path in sorted((Path(run) / REJECTED_DIR).glob("*.json")):
        try:
            total.update({str(k): int(v) for k, v in json.loads(path.read_text()).items()})
        except (OSError, ValueError, AttributeError):
            continue  # a process killed while writing: its counts are lost
    return dict(sorted(total.items()))
