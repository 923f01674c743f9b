"""The run's topic names and types: the one place both engines and the recorder read them."""
from __future__ import annotations

CLOCK = "/clock"
SNAPSHOT = "/world/snapshot"
DEMAND_SUPPLY = "/world/demand_supply"
RADIO_STATS = "/radio/stats"
NEST_VIEW = "/nest/demand_supply"

CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
SNAPSHOT_TYPE = "aita_msgs/msg/WorldSnapshot"
DEMAND_SUPPLY_TYPE = "aita_msgs/msg/DemandSupply"
RADIO_STATS_TYPE = "aita_msgs/msg/RadioStats"
STATUS_TYPE = "aita_msgs/msg/RobotStatus"


def robot_namespace(robot: int) -> str:
    """One namespace per robot."""
    return f"/robot_{robot}"


def status_topic(robot: int) -> str:
    """Where a robot broadcasts its status (the radio listens, the recorder records)."""
    return f"{robot_namespace(robot)}/status"


def recorded_topics(robots: int, caita: bool) -> dict[str, str]:
    """Topic -> type of everything a run's bag holds."""
    topics = {CLOCK: CLOCK_TYPE, SNAPSHOT: SNAPSHOT_TYPE, DEMAND_SUPPLY: DEMAND_SUPPLY_TYPE,
              RADIO_STATS: RADIO_STATS_TYPE}
    if caita:
        topics[NEST_VIEW] = DEMAND_SUPPLY_TYPE
    for robot in range(robots):
        topics[status_topic(robot)] = STATUS_TYPE
    return topics
