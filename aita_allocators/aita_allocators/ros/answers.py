"""A robot process's answers to one step, gathered into the rows its statuses send.

Each node's answer is written into its robot's row as it comes (its broadcast copied once,
straight out of the allocator's table), so the step's statuses need no joining at the end:
keeping every answer and concatenating them cost a copy per robot and ~0.2 ms per step at
40 robots. A group reuses the rows of the steps it has sent (:class:`AnswerPool`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aita_allocators.core.interface import Decision, OwnStatus, Packets
from aita_allocators.core.vocabulary import N_TASKS
from aita_allocators.ros import status_rows
from aita_allocators.ros.status_rows import StatusTable


@dataclass(frozen=True)
class Answer:
    """A node's answer to a step, which its group sends as the node's row of the statuses."""

    step: int
    robot: int
    live: bool
    decision: Decision  # a batch of one
    packets: Packets | OwnStatus | None  # its broadcast (one row), None when it broadcasts nothing
    pose: tuple[float, float, float]
    carrying: bool
    work: np.ndarray  # uint32 [3]


class StepAnswers:
    """The rows of one step of a group's robots (row ``i`` is ``robots[i]``), filled as they
    answer. ``form`` is what the allocator broadcasts: whole tables (:class:`Packets`), its own
    entries (:class:`OwnStatus`), or nothing (None)."""

    def __init__(self, robots: np.ndarray, roster: int, data_width: int, form: type | None) -> None:
        n = robots.shape[0]
        self.robots = robots
        self.answered = np.zeros(n, bool)
        self.count = 0
        self.live = np.zeros(n, bool)
        self.task = np.zeros(n, np.int8)
        self.state = np.zeros(n, np.int8)
        self.go_home = np.zeros(n, bool)
        self.demand_belief = np.zeros((n, N_TASKS))
        self.pose = np.zeros((n, 3))
        self.carrying = np.zeros(n, bool)
        self.work = np.zeros((n, N_TASKS), np.uint32)
        self.packets: Packets | OwnStatus | None = None
        if form is Packets:
            self.packets = Packets.knowing_nobody(robots, roster, np.zeros((n, data_width)))
        elif form is OwnStatus:
            self.packets = OwnStatus(sender=robots.copy(), task=np.full(n, -1, np.int8), state=np.zeros(n, np.int8),
                                     work=np.zeros((n, N_TASKS), np.uint32), heard=np.full(n, -1, np.int64),
                                     data=np.zeros((n, data_width)))

    def put(self, i: int, answer: Answer) -> None:
        """Row ``i``'s answer (a second answer of the same robot replaces the first)."""
        d = answer.decision
        self.live[i], self.task[i], self.state[i] = answer.live, d.task[0], d.state[0]
        self.go_home[i], self.demand_belief[i] = d.go_home[0], d.demand_belief[0]
        self.pose[i], self.carrying[i], self.work[i] = answer.pose, answer.carrying, answer.work
        out = self.packets
        if out is not None:
            sent = answer.packets
            if sent is None:  # broadcasts nothing: no gossip entries
                out.task[i], out.state[i], out.work[i], out.heard[i], out.data[i] = -1, 0, 0, -1, 0.0
            else:
                out.task[i], out.state[i], out.work[i] = sent.task[0], sent.state[0], sent.work[0]
                out.heard[i], out.data[i] = sent.heard[0], sent.data[0]
        if not self.answered[i]:
            self.answered[i] = True
            self.count += 1

    def table(self) -> StatusTable:
        """The answered rows, in the group's robot order."""
        rows = slice(None) if self.count == self.answered.shape[0] else np.flatnonzero(self.answered)
        r = self.robots[rows].shape[0]
        decision = Decision(task=self.task[rows], state=self.state[rows], potential=np.zeros((r, N_TASKS), np.int16),
                            go_home=self.go_home[rows], report=np.zeros(r, bool),
                            demand_belief=self.demand_belief[rows])
        packets = _NOTHING if self.packets is None else self.packets.rows_at(rows) \
            if isinstance(rows, np.ndarray) else self.packets
        return status_rows.table(self.robots[rows], self.live[rows], decision, packets, self.pose[rows],
                                 self.carrying[rows], self.work[rows])

    def clear(self) -> None:
        """Nobody has answered yet (the rows' values are overwritten as robots answer)."""
        self.answered[:] = False
        self.count = 0


class AnswerPool:
    """Rows for the steps a group has pending, reused once a step is sent."""

    def __init__(self, robots: np.ndarray, roster: int, data_width: int, form: type | None) -> None:
        self._make = lambda: StepAnswers(robots, roster, data_width, form)
        self._free: list[StepAnswers] = []

    def take(self) -> StepAnswers:
        """Empty rows for a new step."""
        return self._free.pop() if self._free else self._make()

    def give_back(self, answers: StepAnswers) -> None:
        """Rows whose step has been sent."""
        answers.clear()
        self._free.append(answers)


# A batch that broadcasts nothing (allocators that do not talk).
_NOTHING = Packets.empty(0)
