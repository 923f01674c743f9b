"""Build the ROS 2 messages of a run from the core's arrays (used by both engines)."""
from __future__ import annotations

import numpy as np
from builtin_interfaces.msg import Time
from rosgraph_msgs.msg import Clock

from aita_allocators.ros.convert import sequence
from aita_msgs.msg import DemandSupply, RadioStats, WorldSnapshot, WorldStep
from aita_sim.radio import RadioCounts
from aita_sim.world.model import WorldState


def sim_time(step: int, dt: float) -> Time:
    """Simulated time of a step."""
    ns = int(round(step * dt * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def stamp_ns(step: int, dt: float) -> int:
    """Simulated time of a step, in nanoseconds (the bag's log time)."""
    return int(round(step * dt * 1e9))


def clock(step: int, dt: float) -> Clock:
    """The /clock message of a step."""
    return Clock(clock=sim_time(step, dt))


def demand_supply(step: int, dt: float, demand: np.ndarray, supply: np.ndarray, processed: int) -> DemandSupply:
    """True (or the nest's) demand and supply at a step."""
    msg = DemandSupply(step=step, stamp=sim_time(step, dt), processed=int(processed))
    msg.demand = np.asarray(demand, np.float64)
    msg.supply = np.asarray(supply, np.uint16)
    return msg


def radio_stats(step: int, counts: RadioCounts) -> RadioStats:
    """The radio's counters of one step."""
    return RadioStats(step=step, **counts.as_dict())


def snapshot(world: WorldState, dt: float) -> WorldSnapshot:
    """Everything needed to redraw and analyse the world now."""
    msg = WorldSnapshot(step=world.step, stamp=sim_time(world.step, dt))
    # array.array, not numpy: the generated setters check a numpy array element by element.
    msg.robot_x = sequence("f", world.pos[:, 0], np.float32)
    msg.robot_y = sequence("f", world.pos[:, 1], np.float32)
    msg.robot_theta = sequence("f", world.heading, np.float32)
    msg.robot_task = sequence("b", world.task, np.int8)
    msg.robot_state = sequence("B", world.state, np.uint8)
    msg.robot_carrying = (world.carrying >= 0).tolist()
    msg.robot_active = (world.active & ~world.failed).tolist()
    msg.robot_distance = sequence("f", world.distance, np.float32)
    msg.robot_activity_changes = sequence("I", world.activity_changes, np.uint32)
    msg.robot_task_changes = sequence("I", world.task_changes, np.uint32)
    msg.resource_x = sequence("f", world.res_pos[:, 0], np.float32)
    msg.resource_y = sequence("f", world.res_pos[:, 1], np.float32)
    msg.resource_stage = sequence("B", world.res_stage, np.uint8)
    return msg


def world_step(world: WorldState, live: np.ndarray, dt: float) -> WorldStep:
    """Who is in the arena and where, this step (the radio's and the nest's input)."""
    msg = WorldStep(step=world.step, stamp=sim_time(world.step, dt))
    msg.live = [bool(v) for v in live]
    msg.x = world.pos[:, 0].astype(np.float64)
    msg.y = world.pos[:, 1].astype(np.float64)
    return msg
