"""DAITA with sigmoid feedback (noise-tolerant AITA, Cornejo et al. section 6): a robot
reads LACK with probability 1 / (1 + exp(-lam * q)) of its believed deficit q instead of its
sign, so a belief that is off by one no longer flips every robot at once. The steepness is
``allocators.daita_sigmoid.aita.feedback.lam``."""
from __future__ import annotations

from aita_allocators.algorithms.daita import Daita


class DaitaSigmoid(Daita):
    """DAITA whose feedback is a sigmoid of the believed deficit."""

    name = "daita_sigmoid"
