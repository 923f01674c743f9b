"""``foxglove_bridge``: serves a live run to the Foxglove app over its WebSocket protocol.

Channels, as ``foxglove_bridge`` advertises them (``ros2msg`` schemas, ``cdr`` messages):
/world/markers and /world/poses (the world's viewer topics, every ``ros.viewer_every`` steps),
/world/demand_supply, /world/snapshot, /radio/stats, /nest/demand_supply (CAITA) and /clock.
The sealed topics are heard only from the run (seals zeroed on the way out) and /clock is made
from each step's demand/supply, as the recorder does; the viewer topics carry no seal, so what
the 3D panel draws live is whatever the domain's /world/markers publishers send (the bag's
markers are built from the sealed snapshots). The launcher starts this node once the run is
stepping, so it never counts among the readers the world waits for.
"""
from __future__ import annotations

import sys
from typing import Any

from rclpy.node import Node

from aita_allocators import graph
from aita_allocators.algorithms import uses_nest
from aita_allocators.ros import qos
from aita_allocators.ros.pinning import fix_parameters, subscribe_sealed
from aita_allocators.ros.runtime import message_class, node_main
from aita_allocators.ros.seal import load_run_key
from aita_allocators.ros.validate import Rejections
from aita_sim.recording import messages
from aita_sim.ros.parameters import declared_experiment
from aita_tools.foxglove_server import FoxgloveServer, definitions
from aita_tools.recorder_node import step_of


class FoxgloveBridgeNode(Node):
    """The run's topics, out to Foxglove clients."""

    def __init__(self, config_file: str, host: str, port: int) -> None:
        super().__init__("foxglove_bridge")
        exp = declared_experiment(self, config_file)
        self.dt = exp.run.dt
        self.rejected = Rejections(self.get_logger())
        sealed = {graph.DEMAND_SUPPLY: graph.DEMAND_SUPPLY_TYPE, graph.SNAPSHOT: graph.SNAPSHOT_TYPE,
                  graph.RADIO_STATS: graph.RADIO_STATS_TYPE}
        if uses_nest(exp.run.allocator):
            sealed[graph.NEST_VIEW] = graph.DEMAND_SUPPLY_TYPE
        viewers = {graph.POSES: graph.POSES_TYPE, graph.MARKERS: graph.MARKERS_TYPE,
                   graph.RESOURCES: graph.RESOURCES_TYPE}
        types = {**sealed, **viewers, graph.CLOCK: graph.CLOCK_TYPE}
        self.server = FoxgloveServer(port=port, host=host).start()
        for topic, definition in definitions(types).items():
            self.server.advertise(topic, types[topic], definition)
        self.stamp_ns = 0
        key = load_run_key(config_file)
        for topic, type_name in sealed.items():
            subscribe_sealed(self, message_class(type_name), topic, self._sealed(topic), qos.WATCHER, key,
                             self.rejected, raw=True)
        for topic, type_name in viewers.items():
            self.create_subscription(message_class(type_name), topic, self._viewer(topic), qos.VIEWER, raw=True)
        fix_parameters(self, self.rejected)
        print(f"Foxglove: {self.server.address}", file=sys.stderr, flush=True)

    def _sealed(self, topic: str) -> Any:
        def forward(data: bytes) -> None:
            step = step_of(data)
            stamp = int(round(step * self.dt * 1e9))
            if topic == graph.DEMAND_SUPPLY:
                from rclpy.serialization import serialize_message

                self.stamp_ns = max(self.stamp_ns, stamp)
                self.server.log(graph.CLOCK, serialize_message(messages.clock(step, self.dt)), stamp)
            self.server.log(topic, data, stamp)
        return forward

    def _viewer(self, topic: str) -> Any:
        def forward(data: bytes) -> None:
            self.server.log(topic, data, self.stamp_ns)
        return forward

    def close(self) -> None:
        """Close the clients' connections."""
        self.server.stop()


def main(argv: list[str] | None = None) -> int:
    """Run the bridge until the run ends (the launcher stops it)."""
    return node_main("foxglove_bridge", "Serve a live run to Foxglove (WebSocket).",
                     lambda args: [FoxgloveBridgeNode(args.config, args.host, int(args.port))], argv,
                     extra=[("--host", "address to listen on"), ("--port", "port to listen on")])


if __name__ == "__main__":
    sys.exit(main())
