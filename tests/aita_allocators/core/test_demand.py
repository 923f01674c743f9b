"""The demand bookkeeping: one set of totals gives the batched form's floats exactly."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from aita_allocators.core.demand import DemandParams, demand_from_work


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(0, 500, allow_nan=False), min_size=3, max_size=3), st.floats(0, 20), st.integers(1, 900),
       st.integers(0, 10**6), st.integers(0, 2**31))
def test_one_set_of_totals_is_the_batched_row(initial: list[float], increase: float, period: int, step: int,
                                              seed: int) -> None:
    params = DemandParams(initial=(initial[0], initial[1], initial[2]), increase=increase, period=period)
    totals = np.random.default_rng(seed).integers(0, 10**6, (4, 3))
    batched = demand_from_work(params, step, totals)
    for row in range(4):
        one = demand_from_work(params, step, totals[row])
        assert one.dtype == np.float64 and one.shape == (3,)
        assert one.tobytes() == batched[row].tobytes()
