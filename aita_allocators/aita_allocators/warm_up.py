"""An allocator's compiled kernels made ready before a run's lock step starts.

The allocators' rounds are numba kernels, compiled on their first call or loaded from
numba's cache. On a fresh checkout the first step compiles for seconds (a CAITA run's first
in-process step, 8 robots: 13.8 s cold, 0.23 s from the cache). The in-process engine only
waits; the node set times its steps (a robot silent for ``ros.step_timeout_s`` counts as
unresponsive, a report the nest answers after ``ros.report_timeout_s`` counts as lost), so a
first run that compiles would not equal the in-process run. Each process therefore steps
throwaway copies of its objects before it announces itself.
"""
from __future__ import annotations

import numpy as np

from aita_allocators.algorithms import create
from aita_allocators.core.interface import Context, Inbox, NestReply, Observation, OwnStatus, Packets
from aita_allocators.core.vocabulary import N_TASKS


def allocator(name: str, params: object, context: Context) -> None:
    """Step a throwaway allocator ``name`` (robot 0 of the roster, a batch of one as a robot
    node steps) through the paths a run takes: an empty inbox, a broadcast heard, a nest
    reply delivered."""
    throwaway = create(name, params, context)
    ids = np.zeros(1, np.int64)
    state = throwaway.initial_state(ids)
    nothing = Inbox.nothing(1, context.roster, throwaway.data_width)
    delivered = NestReply.nothing(1)
    delivered.delivered[0] = True
    heard: Packets | OwnStatus | None = None
    for step in range(3):
        inbox = Inbox(packet=np.zeros(1, np.int64), packets=heard) if heard is not None and len(heard) else nothing
        obs = Observation(step=step, robot_ids=ids, carrying=np.array([step == 1]), in_dump=np.array([step == 2]),
                          work_done=np.full((1, N_TASKS), step, np.uint32), inbox=inbox,
                          reply=delivered if step == 2 else NestReply.nothing(1), active=np.ones(1, bool))
        state, _ = throwaway.step(state, obs)
        # Its own broadcast comes back as the next step's (the allocator reuses its arrays).
        heard = throwaway.packets(state).copy() if throwaway.broadcasts else None
