"""The calibrated prior (expected density over the gate, the search-effort map) and
forgetting towards the prior (exact composition, stale contacts lose their flags)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from marine_helpers import believe, make_world

from bt_search.errors import ScenarioError
from marine_sim.params import parse_params
from marine_sim.sensing.contacts import EMPTY, LIKELY, TARGET_H
from marine_sim.sensing.prior import Prior

X, Y = 300.0, 300.0
CAL = {"belief": {"model": "calibrated"}, "current": {"speed": 0.0}}


def test_calibrated_prior_is_the_expected_density_over_the_gate() -> None:
    p = parse_params(CAL)
    area = (600 - 60) ** 2  # entities are placed 30 m in from the edges
    assert p.belief.density == pytest.approx((8 / area, 5 / area, 5 / area, 5 / area))
    prior = Prior(p.belief, p.sensor, p.width, p.height)
    g = 9.0
    got = prior.at(g, X, Y)
    a = math.pi * g * g
    assert got[1:] == pytest.approx([8 / area * a, 5 / area * a, 5 / area * a, 5 / area * a])
    assert sum(got) == pytest.approx(1.0)


def test_calibrated_prior_needs_no_given_prior() -> None:
    with pytest.raises(ScenarioError, match=r"task_params.belief.prior: only with belief.model"):
        parse_params({"belief": {"model": "calibrated",
                                 "prior": {"nothing": 0.7, "target": 0.1, "mine": 0.1,
                                           "object": 0.1}}})
    with pytest.raises(ScenarioError, match=r"task_params.belief.model: unknown value"):
        parse_params({"belief": {"model": "bayes"}})


def test_a_look_lowers_the_prior_where_it_would_have_detected() -> None:
    p = parse_params(CAL)
    prior = Prior(p.belief, p.sensor, p.width, p.height)
    before = prior.at(8.0, X + 20, Y)
    prior.searched(X, Y)
    keep = 1 - p.sensor.p_detect(20.0)
    assert prior.undetected(X + 20, Y) == pytest.approx(keep)
    prior.searched(X + 10, Y)
    assert prior.undetected(X + 20, Y) == pytest.approx(keep * (1 - p.sensor.p_detect(10.0)))
    keep = prior.undetected(X + 20, Y)
    assert prior.at(8.0, X + 20, Y)[TARGET_H] == pytest.approx(before[TARGET_H] * keep)
    assert prior.undetected(X + 200, Y) == 1.0  # out of range: untouched


def _undetected_by_buckets(looks: list[tuple[float, float]], x: float, y: float, r: float,
                           r0: float, pmax: float) -> float:
    """The search-effort map as plain Python: the looks in buckets of ``r`` (a dict), the 3x3
    buckets around ``(x, y)`` column by column, each bucket's looks in the order taken."""
    buckets: dict[tuple[int, int], list[tuple[float, float]]] = {}
    for vx, vy in looks:
        buckets.setdefault((int(vx // r), int(vy // r)), []).append((vx, vy))
    cx, cy = int(x // r), int(y // r)
    k = (1.0 / r0) * (1.0 / r0)
    keep = 1.0
    for gx in (cx - 1, cx, cx + 1):
        for gy in (cy - 1, cy, cy + 1):
            for vx, vy in buckets.get((gx, gy), ()):
                d2 = (vx - x) ** 2 + (vy - y) ** 2
                if d2 <= r * r:
                    keep *= 1.0 - pmax * math.exp(-d2 * k)
    return keep


def test_the_search_effort_map_is_the_bucketed_product_bit_for_bit() -> None:
    """The compiled kernel (or its source uncompiled, MARINE_SIM_JIT=0) against the rule in
    plain Python: equal as floats (the order of the product kept, squares by ``pow``)."""
    p = parse_params(CAL)
    s = p.sensor
    prior = Prior(p.belief, s, p.width, p.height)
    rng = np.random.default_rng(7)
    looks = [tuple(v) for v in rng.uniform(-20.0, 620.0, (300, 2)).tolist()]
    points = rng.uniform(-20.0, 620.0, (400, 2)).tolist()
    for k, (vx, vy) in enumerate(looks):  # more looks than the first room (64)
        prior.searched(vx, vy)
        if k % 50 == 49:
            for x, y in points:
                want = _undetected_by_buckets(looks[:k + 1], x, y, s.max_range, s.r0, s.p_max)
                assert repr(prior.undetected(x, y)) == repr(want), (k, x, y)
    assert min(prior.undetected(x, y) for x, y in points) < 0.01  # the looks count


def test_one_detection_gives_the_share_of_such_detections_from_targets() -> None:
    world = make_world(CAL, [], start=(X, Y))
    s, b = world.params.sensor, world.params.belief
    world.sensor.looks += 1
    world.sensor.update(X, Y, [(X + 30.0, Y, 1, 0)])  # labelled "target", 30 m away
    (c,) = world.sensor.contacts
    pd = s.p_detect(30.0)
    rho = b.density
    fa = s.false_alarm_rate / (math.pi * s.max_range ** 2) / 3  # per m^2, labelled target
    conf = s.confusion
    rates = [fa, rho[0] * pd * conf[3][1], rho[1] * pd * conf[0][1], rho[2] * pd * conf[1][1],
             rho[3] * pd * conf[2][1]]
    assert c.p[TARGET_H] == pytest.approx(rates[2] / sum(rates), rel=1e-2)


def test_forgetting_composes_exactly() -> None:
    p = parse_params({"belief": {"model": "calibrated", "decay_s": 100}})
    prior = Prior(p.belief, p.sensor, p.width, p.height)
    start = [0.05, 0.05, 0.8, 0.05, 0.05]
    twice = prior.forget(prior.forget(start, 30.0), 50.0)
    once = prior.forget(start, 80.0)
    assert twice == pytest.approx(once, rel=1e-12)
    # log-odds against the prior shrink by exp(-dt / tau)
    a = math.exp(-80 / 100)
    lo = math.log(once[TARGET_H] / once[EMPTY])
    want = a * math.log(0.8 / 0.05) + (1 - a) * math.log(prior.base[TARGET_H] / prior.base[EMPTY])
    assert lo == pytest.approx(want)


def test_a_stale_contact_loses_its_flags_and_a_fixed_belief_never_forgets() -> None:
    for decay, keeps in ((60.0, False), (0.0, True)):
        world = make_world({"current": {"speed": 0.0}, "sensor": {"max_range": 0},
                            "belief": {"decay_s": decay}}, [], start=(X, Y))
        c = believe(world, "target", X + 400, Y, p=0.7)
        assert c.flags & LIKELY and world.believed.likely()
        for _ in range(60):  # 120 s, the contact far out of range
            world.sense()
            world.step_physics(world.params.steps_per_tick)
        assert bool(world.believed.likely()) is keeps, decay
        if keeps:
            assert c.p[TARGET_H] == pytest.approx(0.7)
