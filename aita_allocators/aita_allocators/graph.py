"""The node graph's contract: every topic and service name, its type and its QoS (the QoS
profiles themselves are in :mod:`aita_allocators.ros.qos`; this module imports no ROS).

| topic | type | from -> to | QoS |
|---|---|---|---|
| /clock | rosgraph_msgs/Clock | world -> anyone (sim time) | reliable, depth 10 |
| /world/step | aita_msgs/WorldStep | world -> radio, nest | reliable, depth 10 |
| /world/finished | aita_msgs/WorldStep | world -> recorder | reliable + transient local, depth 1 |
| /robot_<i>/sensing | aita_msgs/RobotSensing | world -> robot i | reliable, depth 10 |
| /robot_<i>/assignment | aita_msgs/Assignment | robot i -> world | reliable, depth 10 |
| /robot_<i>/status | aita_msgs/RobotStatus | robot i -> radio, recorder | reliable, depth 10 |
| /robot_<i>/inbox | aita_msgs/RadioPacket | radio -> robot i | reliable, depth 10 |
| /radio/stats | aita_msgs/RadioStats | radio, nest -> recorder | reliable, depth 100 |
| /world/demand_supply | aita_msgs/DemandSupply | world -> recorder | reliable, depth 10 |
| /world/snapshot | aita_msgs/WorldSnapshot | world -> recorder, viewers | reliable + transient local, depth 1 |
| /nest/demand_supply | aita_msgs/DemandSupply | nest -> recorder | reliable, depth 10 |
| /world/poses | geometry_msgs/PoseArray | world -> RViz, Foxglove | best effort, depth 1 |
| /world/markers | visualization_msgs/MarkerArray | world -> RViz, Foxglove | best effort, depth 1 |
| /nest/report (service) | aita_msgs/srv/Report | robots -> nest | services default |
| /nest/ready | std_msgs/UInt32 (the nest's PID) | nest -> world | reliable + transient local, depth 1 |

Why reliable where the radio models loss: loss, range and capacity are applied by the radio
node with seeded draws; the transport itself must not lose a packet on top, or runs stop
being reproducible and the lock step waits for messages that never come. The viewers' topics
are best effort: a missed frame is harmless. Snapshots are transient local so a late viewer
gets the latest one.
"""
from __future__ import annotations

CLOCK = "/clock"
WORLD_STEP = "/world/step"
# The world announces its last step here; the recorder closes the bag once that step is in.
FINISHED = "/world/finished"
SNAPSHOT = "/world/snapshot"
DEMAND_SUPPLY = "/world/demand_supply"
POSES = "/world/poses"
MARKERS = "/world/markers"
RADIO_STATS = "/radio/stats"
NEST_VIEW = "/nest/demand_supply"
REPORT_SERVICE = "/nest/report"
# A nest process announces here (its PID) once every robot's client has found its service;
# the world waits for a new PID after a respawn.
NEST_READY = "/nest/ready"

CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
WORLD_STEP_TYPE = "aita_msgs/msg/WorldStep"
SNAPSHOT_TYPE = "aita_msgs/msg/WorldSnapshot"
DEMAND_SUPPLY_TYPE = "aita_msgs/msg/DemandSupply"
RADIO_STATS_TYPE = "aita_msgs/msg/RadioStats"
STATUS_TYPE = "aita_msgs/msg/RobotStatus"

def robot_namespace(robot: int) -> str:
    """One namespace per robot."""
    return f"/robot_{robot}"


def node_name(robot: int) -> str:
    """The allocator node of a robot."""
    return f"robot_{robot}"


def sensing_topic(robot: int) -> str:
    """World -> robot: what the robot senses this step."""
    return f"{robot_namespace(robot)}/sensing"


def assignment_topic(robot: int) -> str:
    """Robot -> world: the robot's task and state for this step."""
    return f"{robot_namespace(robot)}/assignment"


def status_topic(robot: int) -> str:
    """Robot -> radio: the robot's broadcast."""
    return f"{robot_namespace(robot)}/status"


def inbox_topic(robot: int) -> str:
    """Radio -> robot: the packet (or none) the robot received."""
    return f"{robot_namespace(robot)}/inbox"


def recorded_topics(robots: int, uses_nest: bool) -> dict[str, str]:
    """Topic -> type of everything a run's bag holds."""
    topics = {CLOCK: CLOCK_TYPE, SNAPSHOT: SNAPSHOT_TYPE, DEMAND_SUPPLY: DEMAND_SUPPLY_TYPE,
              RADIO_STATS: RADIO_STATS_TYPE}
    if uses_nest:
        topics[NEST_VIEW] = DEMAND_SUPPLY_TYPE
    for robot in range(robots):
        topics[status_topic(robot)] = STATUS_TYPE
    return topics
