"""Feedback confirmed by two agreeing samples (the self-stabilising idea of Dornhaus, Lynch,
Mallmann-Trenn, Pajak and Radeva): a robot joins a task, grows a potential or climbs towards
CORE only on LACK read twice in a row, and leaves or steps down only on OVERLOAD read twice
in a row; when the last two samples disagree it keeps what it has.

It wraps :func:`aita_allocators.core.aita.aita_round` rather than changing it: AITA runs on
the agreed LACK, then every robot whose deciding sample was undecided is put back.
"""
from __future__ import annotations

import numpy as np

from aita_allocators.core.aita import AitaParams, AitaState, aita_round
from aita_allocators.core.feedback import lack as feedback_lack
from aita_allocators.core.random import CounterRandom, Stream
from aita_allocators.core.vocabulary import State


def confirmed_step(current: AitaState, last_lack: np.ndarray, deficit: np.ndarray, robots: np.ndarray, step: int,
                   rng: CounterRandom, params: AitaParams, active: np.ndarray) -> tuple[AitaState, np.ndarray]:
    """One round on confirmed feedback; returns the new state and this round's samples (the
    ``last_lack`` of the next round). Robots not ``active`` keep state and samples."""
    tasks = deficit.shape[1]
    u_feedback = rng.uniform(Stream.FEEDBACK, robots, step, tasks) if params.feedback.needs_random else None
    sample = feedback_lack(deficit, params.feedback, u_feedback)
    coins = rng.uniform(Stream.AITA, robots, step, 3)
    agreed_lack = sample & last_lack
    undecided = sample != last_lack
    new = aita_round(current, agreed_lack, coins[:, 0], coins[:, 1], coins[:, 2], params, active)
    resting_before = current.state == int(State.RESTING)
    still_resting = resting_before & (new.state == int(State.RESTING))
    # A resting robot's potentials move only on agreed samples.
    new.potential = np.where(undecided & still_resting[:, None], current.potential, new.potential)
    # A working robot moves only when the sample of its own task is agreed.
    own = np.clip(current.task, 0, None).astype(np.intp)
    hold = ~resting_before & undecided[np.arange(own.shape[0]), own]
    new.state = np.where(hold, current.state, new.state)
    new.task = np.where(hold, current.task, new.task)
    new.potential = np.where(hold[:, None], current.potential, new.potential)
    samples = np.where(active[:, None], sample, last_lack)
    return new, samples
