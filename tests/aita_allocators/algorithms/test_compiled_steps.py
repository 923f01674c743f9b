"""Allocators whose whole step is one compiled call (DAITA, response threshold, PSI, GTA's
herd, CBAA, with whole tables) against the gossip template's dozen calls: on the same random
inboxes, carrying, work and departures, every decision and every table entry alike, every step."""
from __future__ import annotations

import numpy as np
import pytest

from aita_allocators.algorithms import create, make_params
from aita_allocators.core.demand import DemandParams
from aita_allocators.core.gossip import GossipAllocator
from aita_allocators.core.interface import Context, Inbox, NestReply, Observation
from aita_allocators.core.random import CounterRandom

CASES = [
    ("daita", {}, {}),
    ("daita", {"round_period": 1, "rounds_while_carrying": True}, {}),
    ("daita", {"round_period": 3}, {"feedback": {"kind": "threshold", "gamma": 1.0}}),
    ("daita", {}, {"feedback": {"lack_at_zero": True}, "potential_rule": "uncapped"}),
    ("threshold", {}, {}),
    ("threshold", {"thresholds": "reinforced", "p_quit": 0.05}, {}),
    ("psi", {}, {}),
    ("psi", {"start": "forager", "moves_while_carrying": True}, {}),
    ("gta", {}, {}),
    ("gta", {"never_idle": True}, {}),
    ("cbaa", {}, {}),
    ("cbaa", {"round_period": 1, "stickiness": 0.0}, {}),
]


@pytest.mark.parametrize("name, section, aita", CASES)
def test_the_compiled_step_is_the_template_step(default_config, name, section, aita) -> None:
    aita_section = default_config["aita"]
    for key, value in aita.items():
        aita_section = {**aita_section, key: {**aita_section[key], **value} if isinstance(value, dict) else value}
    params = make_params(name, {**default_config["allocators"][name], **section}, aita_section)
    robots = 12

    def make():
        context = Context(roster=robots, demand=DemandParams((6.0, 3.0, 2.0), 1.0, 50), gone_after=30,
                          rng=CounterRandom(7))
        return create(name, params, context)

    compiled, template = make(), make()
    ids = np.arange(robots)
    a, b = compiled.initial_state(ids), template.initial_state(ids)
    rng = np.random.default_rng(3)
    work = np.zeros((robots, 3), np.uint32)
    changes = 0
    for step in range(300):
        partner = np.where(rng.random(robots) < 0.7, (ids + rng.integers(1, robots, robots)) % robots, -1)
        carrying, active = rng.random(robots) < 0.3, rng.random(robots) < 0.95
        work += (rng.random((robots, 3)) < 0.05).astype(np.uint32)
        seen = {"step": step, "robot_ids": ids, "carrying": carrying, "in_dump": np.zeros(robots, bool),
                "reply": NestReply.nothing(robots), "active": active}
        before = template.labels(b)[0].copy()
        a, got = compiled.step(a, Observation(**seen, work_done=work.copy(), inbox=Inbox(partner, compiled.packets(a))))
        b, want = GossipAllocator.step(template, b, Observation(**seen, work_done=work.copy(),
                                                                inbox=Inbox(partner, template.packets(b))))
        changes += int((before != want.task).any())
        for field in ("task", "state", "potential", "go_home", "report", "demand_belief"):
            np.testing.assert_array_equal(getattr(got, field), getattr(want, field), err_msg=f"{field}, step {step}")
        np.testing.assert_array_equal(compiled.packets(a).data, template.packets(b).data, err_msg=f"data, {step}")
        for field in ("task", "state", "work", "heard"):
            np.testing.assert_array_equal(getattr(a.memory, field), getattr(b.memory, field),
                                          err_msg=f"table {field}, step {step}")
    assert changes > 10  # tasks changed: the comparison saw the rounds act
