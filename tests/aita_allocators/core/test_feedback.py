"""Binary feedback from a deficit: tie rule and the noisy kinds."""
from __future__ import annotations

import numpy as np

from aita_allocators.core.feedback import FeedbackParams, lack


def params(kind="exact", lack_at_zero=False, gamma=1.0, lam=0.5) -> FeedbackParams:
    return FeedbackParams(kind=kind, lack_at_zero=lack_at_zero, gamma=gamma, lam=lam)


def test_tie_rule() -> None:
    q = np.array([-1.0, 0.0, 1.0])
    assert list(lack(q, params())) == [False, False, True]
    assert list(lack(q, params(lack_at_zero=True))) == [False, True, True]


def test_threshold_noise_only_near_zero() -> None:
    q = np.array([-5.0, -0.5, 0.5, 5.0])
    u = np.array([0.0, 0.0, 0.9, 0.0])
    assert list(lack(q, params("threshold", gamma=1.0), u)) == [False, True, False, True]


def test_sigmoid_probability_matches() -> None:
    u = np.random.default_rng(0).uniform(size=100_000)
    q = np.full_like(u, 2.0)
    share = lack(q, params("sigmoid", lam=0.5), u).mean()
    assert abs(share - 1 / (1 + np.exp(-1.0))) < 0.01
