"""Binary feedback: does a task lack work, or is it overloaded? From a deficit ``q = d - w``.

Exact feedback only looks at the sign of the deficit; the tie rule decides what ``q == 0``
says. The noisy kinds model imperfect sensing (Cornejo et al. section 6): threshold noise
answers at random within ``gamma`` of zero, the sigmoid answers LACK with probability
``1 / (1 + exp(-lam * q))``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from aita_allocators.core.typed_config import require, sub

FeedbackKind = Literal["exact", "threshold", "sigmoid"]


@dataclass(frozen=True)
class FeedbackParams:
    """How a robot turns its believed deficit into LACK / OVERLOAD."""

    kind: FeedbackKind
    # Tie rule: False gives LACK iff q > 0 (settles at d-1..d), True LACK iff q >= 0 (d..d+1).
    lack_at_zero: bool
    # Threshold noise: |q| <= gamma gives a coin flip.
    gamma: float
    # Sigmoid steepness.
    lam: float

    def validate(self, prefix: str) -> None:
        require(self.gamma >= 0, sub(prefix, "gamma"), f"must be >= 0, got {self.gamma}")
        require(self.lam > 0, sub(prefix, "lam"), f"must be > 0, got {self.lam}")

    @property
    def needs_random(self) -> bool:
        """True when the feedback draws random numbers."""
        return self.kind != "exact"


def lack(deficit: np.ndarray, params: FeedbackParams, u: np.ndarray | None = None) -> np.ndarray:
    """LACK (True) or OVERLOAD (False) per entry of ``deficit``; ``u`` are uniforms of the same
    shape, needed by the noisy kinds."""
    exact = deficit >= 0 if params.lack_at_zero else deficit > 0
    if params.kind == "exact":
        return exact
    if u is None:
        raise ValueError(f"feedback kind {params.kind!r} needs uniform draws")
    if params.kind == "threshold":
        return np.where(np.abs(deficit) <= params.gamma, u < 0.5, exact)
    p_lack = 1.0 / (1.0 + np.exp(-params.lam * deficit))
    return u < p_lack
