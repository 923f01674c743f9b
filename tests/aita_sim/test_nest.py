"""The nest as the radio sees it: the exchange's replies, handed back robot by robot."""
from __future__ import annotations

import numpy as np

from aita_sim.nest import Exchange, replies_by_robot
from aita_sim.radio import RadioCounts


def test_only_the_replies_that_got_back_reach_their_robots() -> None:
    legs = Exchange(reached=np.array([True, True, False]), answered=np.array([True, False, False]),
                    task=np.array([2, 1, 0], np.int8), state=np.array([3, 2, 1], np.int8),
                    potential=np.array([[1, 2, 3], [4, 5, 6], [7, 8, 9]], np.int16), demand=np.zeros((3, 3)),
                    counts=RadioCounts())
    reply = replies_by_robot(6, np.array([4, 1, 0]), legs)
    np.testing.assert_array_equal(reply.delivered, [False, False, False, False, True, False])
    assert reply.task[4] == 2 and reply.state[4] == 3
    np.testing.assert_array_equal(reply.potential[4], [1, 2, 3])
    # Robots whose reply was lost, or who never reported, hear nothing.
    assert not reply.potential[[0, 1, 2, 3, 5]].any() and not reply.task[[0, 1, 2, 3, 5]].any()
    assert reply.task.dtype == np.int8 and reply.potential.dtype == np.int16 and reply.delivered.dtype == bool
