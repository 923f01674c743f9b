"""A Foxglove WebSocket server (``foxglove.websocket.v1``, from the ``foxglove-sdk``) that serves
ROS 2 messages the way ``foxglove_bridge`` does: one channel per topic, its schema the ROS
message definition (``ros2msg``, with every nested type, as rosbag2 writes it in MCAP), its
messages the CDR bytes as they travel on DDS. The Foxglove app decodes them with its ROS 2
support, so its 3D panel draws /world/markers and its plots read /world/demand_supply.
"""
from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

DEFAULT_HOST = "127.0.0.1"


@dataclass
class FoxgloveServer:
    """One server and its channels; :meth:`log` sends a message to the clients subscribed to
    its topic (to nobody, cheaply, when none is)."""

    port: int
    host: str = DEFAULT_HOST
    name: str = "aita"
    on_subscribers: Callable[[int], None] | None = None
    _server: Any = None
    _context: Any = None
    _channels: dict[str, Any] = field(default_factory=dict)
    _subscriptions: set[tuple[int, int]] = field(default_factory=set)
    _lock: threading.Lock = field(default_factory=threading.Lock)

    def start(self) -> FoxgloveServer:
        """Listen on host:port (raises OSError when it cannot)."""
        import foxglove
        from foxglove.websocket import ServerListener

        outer = self

        class Listener(ServerListener):
            def on_subscribe(self, client: Any, channel: Any) -> None:
                outer._subscribed(client.id, channel.id, True)

            def on_unsubscribe(self, client: Any, channel: Any) -> None:
                outer._subscribed(client.id, channel.id, False)

        self._context = foxglove.Context()
        try:
            self._server = foxglove.start_server(name=self.name, host=self.host, port=self.port,
                                                 server_listener=Listener(), supported_encodings=["cdr"],
                                                 context=self._context)
        except Exception as error:  # noqa: BLE001 - the SDK raises its own error types
            raise OSError(f"cannot serve Foxglove on {self.host}:{self.port}: {error}") from None
        return self

    @property
    def address(self) -> str:
        """Where the Foxglove app connects."""
        return f"ws://{self.host}:{self._server.port if self._server is not None else self.port}"

    @property
    def subscriptions(self) -> int:
        """Channel subscriptions of the connected clients."""
        with self._lock:
            return len(self._subscriptions)

    def _subscribed(self, client: int, channel: int, on: bool) -> None:
        with self._lock:
            if on:
                self._subscriptions.add((client, channel))
            else:
                self._subscriptions.discard((client, channel))
            count = len(self._subscriptions)
        if self.on_subscribers is not None:
            self.on_subscribers(count)

    def advertise(self, topic: str, type_name: str, definition: str) -> None:
        """A channel for ``topic`` of ROS type ``type_name`` ('pkg/msg/Type') and its full
        message definition (ros2msg)."""
        import foxglove

        if topic in self._channels:
            return
        schema = foxglove.Schema(name=type_name, encoding="ros2msg", data=definition.encode())
        self._channels[topic] = foxglove.Channel(topic, schema=schema, message_encoding="cdr", context=self._context)

    def log(self, topic: str, data: bytes, stamp_ns: int) -> None:
        """Send one CDR message on an advertised topic, stamped with simulated time."""
        self._channels[topic].log(data, log_time=stamp_ns)

    def stop(self) -> None:
        """Close every client connection and the listening socket."""
        if self._server is not None:
            self._server.stop()
            self._server = None


def definitions(type_names: dict[str, str]) -> dict[str, str]:
    """Topic -> full ros2msg definition for topics of the given types (from the bag typestore,
    so live channels carry the schemas a recorded bag carries)."""
    from aita_sim.recording.bag import typestore

    store = typestore()
    return {topic: store.generate_msgdef(type_name)[0] for topic, type_name in type_names.items()}
