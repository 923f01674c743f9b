"""The node graph's contract: every topic and service name, its type and its QoS (the QoS
profiles themselves are in :mod:`aita_allocators.ros.qos`; this module imports no ROS).

| topic | type | from -> to | QoS |
|---|---|---|---|
| /clock | rosgraph_msgs/Clock | world -> viewers (sim time); bag: the recorder's, per step | reliable, depth 10 |
| /world/sensing | aita_msgs/WorldSensing | world -> every robot (its row), radio, nest | reliable, TL, depth 100 |
| /world/finished | aita_msgs/WorldStep | world -> recorder | reliable, TL, depth 1 |
| /robots/status | aita_msgs/RobotStatuses | each robot process -> world, radio, recorder | reliable, TL, depth 100 |
| /robot_<i>/status (bag only) | aita_msgs/RobotStatus | recorder -> bag, at the status decimation | - |
| /radio/delivery | aita_msgs/RadioDelivery | radio -> every robot (its packet) | reliable, TL, depth 100 |
| /radio/stats | aita_msgs/RadioStats | radio, nest -> recorder | reliable, TL, depth 100 |
| /world/demand_supply | aita_msgs/DemandSupply | world -> recorder | reliable, TL, depth 100 |
| /world/snapshot | aita_msgs/WorldSnapshot | world -> recorder, viewers | reliable, TL, depth 1 |
| /nest/demand_supply | aita_msgs/DemandSupply | nest -> recorder | reliable, TL, depth 100 |
| /world/poses | geometry_msgs/PoseArray | world -> RViz, Foxglove; bag: beside each snapshot | best effort, depth 1 |
| /world/markers | visualization_msgs/MarkerArray | world -> viewers; bag: beside each snapshot | best effort, depth 1 |
| /world/resources | sensor_msgs/PointCloud2 | world -> viewers (at snapshots); bag: as markers | best effort, 1 |
| /nest/report (service) | aita_msgs/srv/Report | robots -> nest | services default |
| /nest/ready | aita_msgs/NestReady (the nest's PID) | nest -> world | reliable, TL, depth 1 |
| /recorder/ready | aita_msgs/RecorderReady | recorder -> world | reliable, TL, depth 1 |
| /robots/ready | aita_msgs/RobotsReady (PID, robots) | robot processes -> world | reliable, TL, depth 1 |
| /radio/ready | aita_msgs/RadioReady | radio -> world | reliable, TL, depth 1 |

(TL: transient local.)

Per step the data plane moves one sensing message, one RobotStatuses per robot process and
one radio delivery, statuses in both as a StatusRows table (flat arrays, a row per robot): a
robot's assignment travels in its status, each robot node computes its
own, and the robots one process hosts send theirs together and share one subscription to each
batched topic (each robot reads its own row). Messages between processes, not nodes, are what
a step costs (about 50-150 us of CPU each here against 11 us within a process).

Every aita_msgs message carries the run's seal (:mod:`aita_allocators.ros.seal`) and is heard
only from the run's own processes; /clock and the viewers' topics (standard types, no seal)
are read by no node of the run, and the recorder writes its own.

Why reliable where the radio models loss: loss, range and capacity are applied by the radio
node with seeded draws; the transport itself must not lose a packet on top, or runs stop
being reproducible and the lock step waits for messages that never come. The viewers' topics
are best effort: a missed frame is harmless. The run's own topics are transient local, so a
reader that matched a writer late (or a late viewer) still gets what was sent before; the
world starts only on sealed announcements of every process (the ``*/ready`` topics), never
on endpoint counts, which any process on the domain could inflate.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

CLOCK = "/clock"
SENSING = "/world/sensing"
STATUSES = "/robots/status"
DELIVERY = "/radio/delivery"
# The world announces its last step here; the recorder closes the bag once that step is in.
FINISHED = "/world/finished"
SNAPSHOT = "/world/snapshot"
DEMAND_SUPPLY = "/world/demand_supply"
POSES = "/world/poses"
MARKERS = "/world/markers"
RESOURCES = "/world/resources"
RADIO_STATS = "/radio/stats"
NEST_VIEW = "/nest/demand_supply"
REPORT_SERVICE = "/nest/report"
# A nest process announces here (its PID) once every robot's client has found its service;
# the world waits for a new PID after a respawn.
NEST_READY = "/nest/ready"
# The recorder announces here once its readers have matched every publisher it records; the
# world's first step waits for it.
RECORDER_READY = "/recorder/ready"
# Each robot process announces here (its PID and robots) once it hears the world (and the
# radio); the world's first step waits for every robot.
ROBOTS_READY = "/robots/ready"
# The radio announces here once it listens; the world's first step waits for it (allocators
# that talk).
RADIO_READY = "/radio/ready"

CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
SNAPSHOT_TYPE = "aita_msgs/msg/WorldSnapshot"
DEMAND_SUPPLY_TYPE = "aita_msgs/msg/DemandSupply"
RADIO_STATS_TYPE = "aita_msgs/msg/RadioStats"
STATUS_TYPE = "aita_msgs/msg/RobotStatus"
STATUSES_TYPE = "aita_msgs/msg/RobotStatuses"
POSES_TYPE = "geometry_msgs/msg/PoseArray"
MARKERS_TYPE = "visualization_msgs/msg/MarkerArray"
RESOURCES_TYPE = "sensor_msgs/msg/PointCloud2"
# Topics a recorder builds from each snapshot instead of subscribing to them.
FROM_SNAPSHOT = (POSES, MARKERS, RESOURCES)

def robot_namespace(robot: int) -> str:
    """One namespace per robot."""
    return f"/robot_{robot}"


def node_name(robot: int) -> str:
    """The allocator node of a robot."""
    return f"robot_{robot}"


def status_topic(robot: int) -> str:
    """The bag's topic of a robot's statuses (live, they travel in :data:`STATUSES`)."""
    return f"{robot_namespace(robot)}/status"


def recorded_topics(robots: int, uses_nest: bool) -> dict[str, str]:
    """Topic -> type of everything a run's bag holds."""
    topics = {CLOCK: CLOCK_TYPE, SNAPSHOT: SNAPSHOT_TYPE, DEMAND_SUPPLY: DEMAND_SUPPLY_TYPE,
              RADIO_STATS: RADIO_STATS_TYPE, POSES: POSES_TYPE, MARKERS: MARKERS_TYPE, RESOURCES: RESOURCES_TYPE}
    if uses_nest:
        topics[NEST_VIEW] = DEMAND_SUPPLY_TYPE
    for robot in range(robots):
        topics[status_topic(robot)] = STATUS_TYPE
    return topics


def robot_groups(robots: int, processes: int, alone: tuple[int, ...] = (),
                 remote: Sequence[Sequence[int]] = (), at_least: int = 1) -> list[list[int]]:
    """The robots each robot process hosts: every robot in ``alone`` (those the fault
    schedule kills) in a process of its own, the others of each host spread evenly over
    ``processes`` processes (fewer when it has fewer robots than ``at_least`` per process,
    one at least), each remote host's robots (``remote``, see :mod:`aita_allocators.placement`)
    in processes of their own after this host's."""
    single = sorted(set(alone))
    away = {r for host in remote for r in host}
    hosts = [[r for r in range(robots) if r not in away]] + [sorted(host) for host in remote]
    groups: list[list[int]] = []
    for members in hosts:
        groups += [[r] for r in members if r in single]
        others = [r for r in members if r not in single]
        count = max(min(processes, len(others) // at_least), 1) if others else 0
        bounds = [len(others) * i // count for i in range(count + 1)] if count else []
        groups += [others[a:b] for a, b in zip(bounds[:-1], bounds[1:])]
    return groups


@dataclass(frozen=True)
class TopicQos:
    """A topic's QoS in words (the profiles are built in :mod:`aita_allocators.ros.qos`; the bag
    records these as each topic's offered QoS, so a replay offers what the run did)."""

    reliable: bool
    transient_local: bool
    depth: int


def recorded_qos(topic: str) -> TopicQos:
    """The QoS the run's publishers offer on a recorded topic."""
    if topic == SNAPSHOT:
        return TopicQos(reliable=True, transient_local=True, depth=1)
    if topic in FROM_SNAPSHOT:
        return TopicQos(reliable=False, transient_local=False, depth=1)
    if topic in (RADIO_STATS, DEMAND_SUPPLY, NEST_VIEW) or topic.endswith("/status"):
        return TopicQos(reliable=True, transient_local=True, depth=100)
    return TopicQos(reliable=True, transient_local=False, depth=10)
