"""AITA, the ant-inspired task allocation state machine (Cornejo, Dornhaus, Lynch, Nagpal,
DISC 2014, Algorithm 1), vectorised over a batch of robots.

Each robot has a state, a current task and a potential ``rho[t]`` in 0..3 per task. Only
TEMP_WORKER and CORE_WORKER work. One call of :func:`aita_round` is one round for every robot
in the batch, given each robot's LACK/OVERLOAD feedback per task.

The potential rule. The paper prints ``rho[t] = max(rho[t] + 1, 3)`` on lack. Taken literally
the potential jumps to 3 on the first lack and then climbs past 3 whenever the 1/2 coin fails,
so the robot is never a candidate again (the thesis' "stuck robot"). The default
``corrected`` rule is ``min(rho[t] + 1, 3)``; ``paper_literal`` keeps the printed rule so the
flaw can be shown; ``uncapped`` is the thesis program's: ``rho[t] + 1`` without a cap, a
candidate at ``rho[t] >= 3``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from aita_allocators.core.feedback import FeedbackParams
from aita_allocators.core.feedback import lack as feedback_lack
from aita_allocators.core.random import CounterRandom, Stream
from aita_allocators.core.typed_config import require, sub
from aita_allocators.core.vocabulary import NO_TASK, State

# Plain ints for the hot loop (IntEnum attribute access costs a Python call each time).
_RESTING, _FIRST, _SECOND, _TEMP, _CORE = (int(s) for s in State)

PotentialRule = Literal["corrected", "paper_literal", "uncapped"]
# Where "uncapped" potentials stop: what the nest's messages carry (uint8).
POTENTIAL_CEILING = 255



@dataclass(frozen=True)
class AitaParams:
    """The knobs of AITA; the YAML defaults are the paper's values."""

    potential_rule: PotentialRule
    # Potentials are two-bit values: a task is a candidate when its potential equals this.
    potential_max: int
    # RESTING with a candidate joins with this probability (paper: 1/2).
    p_join: float
    # FIRST_RESERVE on lack becomes TEMP_WORKER with this probability, else SECOND_RESERVE (paper: 1/2).
    p_reserve_to_temp: float
    feedback: FeedbackParams

    def validate(self, prefix: str) -> None:
        require(self.potential_max >= 1, sub(prefix, "potential_max"), "must be >= 1")
        for name in ("p_join", "p_reserve_to_temp"):
            value = getattr(self, name)
            require(0.0 <= value <= 1.0, sub(prefix, name), f"must be a probability in [0, 1], got {value}")


def potential_ceiling(params: AitaParams) -> int:
    """The largest potential the rule can produce."""
    return params.potential_max if params.potential_rule == "corrected" else POTENTIAL_CEILING


@dataclass
class AitaState:
    """AITA's per-robot state, as arrays over a batch of robots."""

    state: np.ndarray  # int8 [B], State values
    task: np.ndarray  # int8 [B], task index or NO_TASK
    potential: np.ndarray  # int16 [B, T]

    @classmethod
    def initial(cls, robots: int, tasks: int) -> AitaState:
        """Everyone RESTING, no task, all potentials 0 (the paper's start)."""
        return cls(state=np.full(robots, State.RESTING, np.int8),
                   task=np.full(robots, NO_TASK, np.int8),
                   potential=np.zeros((robots, tasks), np.int16))

    def copy(self) -> AitaState:
        """A deep copy (rounds return new arrays, but callers may keep old states)."""
        return AitaState(self.state.copy(), self.task.copy(), self.potential.copy())

    def take(self, index: np.ndarray) -> AitaState:
        """The sub-batch of robots at ``index``."""
        return AitaState(self.state[index], self.task[index], self.potential[index])


def aita_round(current: AitaState, lack: np.ndarray, u_join: np.ndarray, u_choice: np.ndarray,
               u_reserve: np.ndarray, params: AitaParams, active: np.ndarray | None = None) -> AitaState:
    """One AITA round for every robot of the batch.

    ``lack`` is bool [B, T] (True = LACK); the ``u_*`` are uniforms in [0, 1) of shape [B]:
    the join coin, the candidate choice, and the FIRST_RESERVE coin. Robots where ``active``
    is False (e.g. carrying a resource) keep their state untouched.
    """
    state, task, rho = current.state, current.task, current.potential
    batch = state.shape[0]
    top = params.potential_max
    new_state, new_task, new_rho = state.copy(), task.copy(), rho.copy()

    own = np.clip(task, 0, None).astype(np.intp)
    lack_own = lack[np.arange(batch), own]

    # RESTING: update potentials, then maybe join one candidate task.
    resting = state == _RESTING
    rule = params.potential_rule
    # Above 3 a potential only tells "stuck" (paper_literal) or "still a candidate" (uncapped):
    # both stop at the ceiling the messages carry, which changes no decision.
    grown = np.minimum(rho + 1, top) if rule == "corrected" else np.minimum(
        np.maximum(rho + 1, top) if rule == "paper_literal" else rho + 1, POTENTIAL_CEILING)
    rho_resting = np.where(lack, grown, 0).astype(rho.dtype)
    candidates = rho_resting >= top if rule == "uncapped" else rho_resting == top
    n_candidates = candidates.sum(axis=1)
    join = resting & (n_candidates > 0) & (u_join < params.p_join)
    # The k-th candidate, k uniform in [0, n_candidates).
    k = np.minimum((u_choice * n_candidates).astype(np.int64), np.maximum(n_candidates - 1, 0))
    chosen = np.argmax(np.cumsum(candidates, axis=1) > k[:, None], axis=1)
    new_rho[resting] = rho_resting[resting]
    new_rho[join] = 0
    new_task[join] = chosen[join]
    new_state[join] = _TEMP

    temp = state == _TEMP
    new_state[temp] = np.where(lack_own[temp], _CORE, _FIRST)

    core = state == _CORE
    new_state[core] = np.where(lack_own[core], _CORE, _TEMP)

    first = state == _FIRST
    first_next = np.where(u_reserve < params.p_reserve_to_temp, _TEMP, _SECOND)
    new_state[first] = np.where(lack_own[first], first_next[first], _RESTING)

    second = state == _SECOND
    new_state[second] = np.where(lack_own[second], _TEMP, _RESTING)

    # A robot that falls back to RESTING forgets its task.
    to_rest = (new_state == _RESTING) & ~resting
    new_task[to_rest] = NO_TASK

    if active is not None:
        frozen = ~active
        new_state[frozen], new_task[frozen], new_rho[frozen] = state[frozen], task[frozen], rho[frozen]
    return AitaState(new_state, new_task, new_rho)


def aita_step(current: AitaState, deficit: np.ndarray, robots: np.ndarray, step: int,
              rng: CounterRandom, params: AitaParams, active: np.ndarray | None = None) -> AitaState:
    """Feedback from each robot's believed deficit ``[B, T]``, then one :func:`aita_round`,
    with every coin keyed by (robot, step)."""
    tasks = deficit.shape[1]
    u_feedback = rng.uniform(Stream.FEEDBACK, robots, step, tasks) if params.feedback.needs_random else None
    lack = feedback_lack(deficit, params.feedback, u_feedback)
    # One keyed draw of three uniforms: the join coin, the candidate choice, the reserve coin.
    coins = rng.uniform(Stream.AITA, robots, step, 3)
    return aita_round(current, lack, coins[:, 0], coins[:, 1], coins[:, 2], params, active)
