"""Build the ROS 2 messages of a run from the core's arrays (used by both engines)."""
from __future__ import annotations

import numpy as np
from builtin_interfaces.msg import Time
from rosgraph_msgs.msg import Clock

from aita_allocators.core.interface import Decision, Packets
from aita_msgs.msg import DemandSupply, RadioStats, RobotStatus, WorldSnapshot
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
    msg.robot_x = world.pos[:, 0].astype(np.float32)
    msg.robot_y = world.pos[:, 1].astype(np.float32)
    msg.robot_theta = world.heading.astype(np.float32)
    msg.robot_task = world.task.astype(np.int8)
    msg.robot_state = world.state.astype(np.uint8)
    msg.robot_carrying = [bool(c) for c in world.carrying >= 0]
    msg.robot_active = [bool(a) for a in world.active & ~world.failed]
    msg.robot_distance = world.distance.astype(np.float32)
    msg.robot_switches = world.switches.astype(np.uint32)
    msg.resource_x = world.res_pos[:, 0].astype(np.float32)
    msg.resource_y = world.res_pos[:, 1].astype(np.float32)
    msg.resource_stage = world.res_stage.astype(np.uint8)
    return msg


def status(step: int, row: int, packets: Packets, decision: Decision, pose: np.ndarray, carrying: bool,
           work: np.ndarray) -> RobotStatus:
    """Robot ``packets.sender[row]``'s broadcast: its status, belief and gossip table."""
    robot = int(packets.sender[row]) if len(packets) else int(row)
    msg = RobotStatus(step=step, robot_id=robot, task=int(decision.task[row]), state=int(decision.state[row]),
                      carrying=bool(carrying))
    msg.pose.x, msg.pose.y = float(pose[0]), float(pose[1])
    msg.pose.theta = float(pose[2]) if pose.shape[0] > 2 else 0.0
    msg.work_done = np.asarray(work, np.uint32)
    # NaN says "this allocator holds no belief" (RND, CAITA robots).
    msg.demand_belief = np.asarray(decision.demand_belief[row], np.float64)
    if len(packets):
        known = np.flatnonzero(packets.heard[row] >= 0)
        msg.known_ids = known.astype(np.uint16)
        msg.known_tasks = packets.task[row, known].astype(np.int8)
        msg.known_states = packets.state[row, known].astype(np.uint8)
        msg.known_work = packets.work[row, known].astype(np.uint32).ravel()
        msg.known_heard_step = packets.heard[row, known].astype(np.uint32)
        data = np.zeros(4)
        data[: packets.data.shape[1]] = packets.data[row]
        msg.allocator_data = data
    return msg


def packets_from_statuses(statuses: list[RobotStatus], roster: int, data_width: int) -> Packets:
    """The inverse of :func:`status`: rebuild broadcast rows (ROS nodes receive messages)."""
    p = len(statuses)
    packets = Packets(sender=np.zeros(p, np.int64), task=np.full((p, roster), -1, np.int8),
                      state=np.zeros((p, roster), np.int8), work=np.zeros((p, roster, 3), np.uint32),
                      heard=np.full((p, roster), -1, np.int64), data=np.zeros((p, data_width)))
    for row, msg in enumerate(statuses):
        packets.sender[row] = msg.robot_id
        ids = np.asarray(msg.known_ids, np.int64)
        packets.task[row, ids] = np.asarray(msg.known_tasks, np.int8)
        packets.state[row, ids] = np.asarray(msg.known_states, np.int8)
        packets.work[row, ids] = np.asarray(msg.known_work, np.uint32).reshape(-1, 3)
        packets.heard[row, ids] = np.asarray(msg.known_heard_step, np.int64)
        if data_width:
            packets.data[row] = np.asarray(msg.allocator_data, np.float64)[:data_width]
    return packets
