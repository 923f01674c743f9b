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

import numba as nb
import numpy as np

from aita_allocators.core.feedback import FeedbackParams
from aita_allocators.core.feedback import lack as feedback_lack
from aita_allocators.core.random import CounterRandom, Stream, uniform_block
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
    batch = current.state.shape[0]
    state, task, rho = _round(current.state, current.task, current.potential, np.asarray(lack, np.bool_),
                              np.asarray(u_join, np.float64), np.asarray(u_choice, np.float64),
                              np.asarray(u_reserve, np.float64), params.potential_max,
                              _RULE_CODES[params.potential_rule], POTENTIAL_CEILING, params.p_join,
                              params.p_reserve_to_temp,
                              np.ones(batch, np.bool_) if active is None else np.asarray(active, np.bool_))
    return AitaState(state, task, rho)


_RULE_CODES = {"corrected": 0, "paper_literal": 1, "uncapped": 2}


@nb.njit(cache=True)
def _round(state: np.ndarray, task: np.ndarray, rho: np.ndarray, lack: np.ndarray, u_join: np.ndarray,
           u_choice: np.ndarray, u_reserve: np.ndarray, top: int, rule: int, ceiling: int, p_join: float,
           p_reserve: float, active: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Algorithm 1, robot by robot (compiled: a batch of one, as a ROS robot node runs it,
    costs what the batch of thousands costs per robot)."""
    new_state, new_task, new_rho = state.copy(), task.copy(), rho.copy()
    tasks = rho.shape[1]
    for b in range(state.shape[0]):
        if not active[b]:
            continue
        s = state[b]
        lack_own = lack[b, max(task[b], 0)]
        if s == _RESTING:
            # Potentials grow on lack (by the run's rule) and reset on overload; a task whose
            # potential reaches the top is a candidate.
            candidates = 0
            for t in range(tasks):
                grown = 0
                if lack[b, t]:
                    grown = rho[b, t] + 1
                    if rule == 0:
                        grown = min(grown, top)
                    elif rule == 1:
                        # Above 3 a potential only tells "stuck" (paper_literal) or "still a
                        # candidate" (uncapped): both stop at the ceiling the messages carry.
                        grown = min(max(grown, top), ceiling)
                    else:
                        grown = min(grown, ceiling)
                new_rho[b, t] = grown
                if (grown >= top) if rule == 2 else (grown == top):
                    candidates += 1
            if candidates > 0 and u_join[b] < p_join:
                # The k-th candidate, k uniform in [0, candidates).
                k = min(int(u_choice[b] * candidates), candidates - 1)
                chosen = 0
                for t in range(tasks):
                    g = new_rho[b, t]
                    if (g >= top) if rule == 2 else (g == top):
                        if k == 0:
                            chosen = t
                            break
                        k -= 1
                new_rho[b, :] = 0
                new_task[b] = chosen
                new_state[b] = _TEMP
        elif s == _TEMP:
            new_state[b] = _CORE if lack_own else _FIRST
        elif s == _CORE:
            new_state[b] = _CORE if lack_own else _TEMP
        elif s == _FIRST:
            new_state[b] = (_TEMP if u_reserve[b] < p_reserve else _SECOND) if lack_own else _RESTING
        elif s == _SECOND:
            new_state[b] = _TEMP if lack_own else _RESTING
        # A robot that falls back to RESTING forgets its task.
        if new_state[b] == _RESTING and s != _RESTING:
            new_task[b] = NO_TASK
    return new_state, new_task, new_rho


def aita_step(current: AitaState, deficit: np.ndarray, robots: np.ndarray, step: int,
              rng: CounterRandom, params: AitaParams, active: np.ndarray | None = None) -> AitaState:
    """Feedback from each robot's believed deficit ``[B, T]``, then one :func:`aita_round`,
    with every coin keyed by (robot, step)."""
    feedback = params.feedback
    robots = np.asarray(robots, np.int64)
    batch = robots.shape[0]
    active_arr = np.ones(batch, np.bool_) if active is None else np.asarray(active, np.bool_)
    if feedback.kind in _FUSED_FEEDBACK:
        # Draws, feedback and round in one compiled call (a batch of one, as each ROS robot
        # node runs it, spent ~14 us in a dozen array calls around the round; now ~6).
        state, task, rho = keyed_step(current.state, current.task, current.potential,
                                      np.asarray(deficit, np.float64), robots, int(step), rng.seed_key,
                                      *compiled_step_args(params), active_arr)
        return AitaState(state, task, rho)
    tasks = deficit.shape[1]
    u_feedback = rng.uniform(Stream.FEEDBACK, robots, step, tasks) if feedback.needs_random else None
    lack = feedback_lack(deficit, feedback, u_feedback)
    # One keyed draw of three uniforms: the join coin, the candidate choice, the reserve coin.
    coins = rng.uniform(Stream.AITA, robots, step, 3)
    return aita_round(current, lack, coins[:, 0], coins[:, 1], coins[:, 2], params, active_arr)


# Feedback kinds the compiled step computes itself (the sigmoid keeps numpy's exp, so its
# answers stay numpy's to the last bit).
_FUSED_FEEDBACK = {"exact": 0, "threshold": 1}
_STREAM_FEEDBACK, _STREAM_AITA = int(Stream.FEEDBACK), int(Stream.AITA)

CompiledStepArgs = tuple[int, bool, float, int, int, int, float, float]


def compiled_step_args(params: AitaParams) -> CompiledStepArgs:
    """What :func:`keyed_step` takes between the seed key and ``active`` for ``params``
    (whose feedback must be one it computes: see :func:`fuses_feedback`)."""
    feedback = params.feedback
    return (_FUSED_FEEDBACK[feedback.kind], feedback.lack_at_zero, float(feedback.gamma), params.potential_max,
            _RULE_CODES[params.potential_rule], POTENTIAL_CEILING, params.p_join, params.p_reserve_to_temp)


def fuses_feedback(params: AitaParams) -> bool:
    """Whether :func:`keyed_step` computes this feedback itself (else call :func:`aita_step`)."""
    return params.feedback.kind in _FUSED_FEEDBACK


@nb.njit(cache=True)
def keyed_step(state: np.ndarray, task: np.ndarray, rho: np.ndarray, deficit: np.ndarray, robots: np.ndarray,
               step: int, seed_key: np.uint64, feedback: int, lack_at_zero: bool, gamma: float, top: int, rule: int,
               ceiling: int, p_join: float, p_reserve: float, active: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`aita_step` for exact or threshold feedback: the same keyed draws
    (``CounterRandom.uniform``'s), then :func:`_round`."""
    lack = deficit >= 0 if lack_at_zero else deficit > 0
    if feedback == 1:
        noisy = np.abs(deficit) <= gamma
        lack = np.where(noisy, uniform_block(seed_key, _STREAM_FEEDBACK, robots, step, deficit.shape[1], 0) < 0.5,
                        lack)
    coins = uniform_block(seed_key, _STREAM_AITA, robots, step, 3, 0)
    return _round(state, task, rho, lack, coins[:, 0].copy(), coins[:, 1].copy(), coins[:, 2].copy(), top, rule,
                  ceiling, p_join, p_reserve, active)
