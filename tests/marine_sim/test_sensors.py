"""The sonar's statistics match its parameters, and the belief is a proper Bayes filter."""

from __future__ import annotations

import math

import pytest
from marine_helpers import believe, make_world

from marine_sim.map.entities import CLUTTER, MINE, OBJECT, TARGET
from marine_sim.params import KINDS, LABELS, SensorParams
from marine_sim.sensing.contacts import CLUTTER_H, EMPTY, MINE_H, OBJECT_H, TARGET_H
from marine_sim.world import World

N = 4000
X, Y = 300.0, 300.0


def _binomial_ok(count: int, n: int, p: float, sigmas: float = 4.0) -> bool:
    sd = math.sqrt(max(p * (1 - p), 1e-12) / n)
    return abs(count / n - p) <= sigmas * sd + 1e-12


def _sample_world(entities: list[tuple[str, float, float]], **sensor: float) -> World:
    params = {"sensor": {"false_alarm_rate": 0.0, **sensor}, "current": {"speed": 0.0}}
    return make_world(params, entities, seed=7, start=(X, Y))


@pytest.mark.parametrize("r", [0.0, 20.0, 40.0, 60.0, 69.0])
def test_detection_rate_falls_with_range_as_parameterized(r: float) -> None:
    world = _sample_world([("target", X + r, Y)])
    hits = sum(len(world.sensor.sample(X, Y, world.entities)) for _ in range(N))
    p = SensorParams().p_detect(r)
    assert p == pytest.approx(0.9 * math.exp(-((r / 40.0) ** 2)))
    assert _binomial_ok(hits, N, p), (hits / N, p)


def test_nothing_is_detected_beyond_max_range() -> None:
    world = _sample_world([("target", X + 71.0, Y), ("mine", X, Y - 80.0)])
    assert all(not world.sensor.sample(X, Y, world.entities) for _ in range(500))


@pytest.mark.parametrize("kind", [TARGET, MINE, OBJECT, CLUTTER])
def test_labels_follow_the_confusion_matrix(kind: int) -> None:
    world = _sample_world([(KINDS[kind], X + 5.0, Y)])
    labels = [d[2] for _ in range(N) for d in world.sensor.sample(X, Y,
                                                                   world.entities)]
    row = world.params.sensor.confusion[kind]
    for label in range(len(LABELS)):
        assert _binomial_ok(labels.count(label), len(labels), row[label]), (LABELS[label],)


def test_false_alarms_have_the_given_rate_and_spread_over_the_footprint() -> None:
    world = make_world({"sensor": {"false_alarm_rate": 0.5}}, [], seed=3, start=(X, Y))
    dets = [d for _ in range(N) for d in world.sensor.sample(X, Y, world.entities)]
    lam = 0.5
    assert abs(len(dets) / N - lam) <= 4 * math.sqrt(lam / N)
    rmax = world.params.sensor.max_range
    ranges = [math.hypot(d[0] - X, d[1] - Y) for d in dets]
    assert max(ranges) <= rmax
    assert all(d[3] == -1 for d in dets)
    # uniform over the disc: a quarter of them within half the range
    assert _binomial_ok(sum(r <= rmax / 2 for r in ranges), len(dets), 0.25)
    for label in (1, 2, 3):  # target, mine, object; never "clutter"
        assert _binomial_ok(sum(d[2] == label for d in dets), len(dets), 1 / 3)


def test_detections_are_noisy_around_the_truth() -> None:
    world = _sample_world([("mine", X + 30.0, Y)])
    dets = [d for _ in range(N) for d in world.sensor.sample(X, Y, world.entities)]
    sd = 1.5 + 0.03 * 30.0
    xs = [d[0] - (X + 30.0) for d in dets]
    mean = sum(xs) / len(xs)
    var = sum((v - mean) ** 2 for v in xs) / len(xs)
    assert abs(mean) < 4 * sd / math.sqrt(len(xs))
    assert math.sqrt(var) == pytest.approx(sd, rel=0.1)


@pytest.mark.parametrize("kind,hyp", [("target", TARGET_H), ("mine", MINE_H),
                                      ("object", OBJECT_H), ("clutter", CLUTTER_H)])
def test_belief_converges_to_the_true_class_with_repeated_looks(kind: str, hyp: int) -> None:
    world = make_world({"current": {"speed": 0.0}}, [(kind, X + 15.0, Y)], seed=11,
                       start=(X, Y))
    for _ in range(60):
        world.sense()
    c = min(world.sensor.contacts, key=lambda c: math.hypot(c.x - X - 15.0, c.y - Y))
    assert math.hypot(c.x - X - 15.0, c.y - Y) < 2.0
    assert c.p[hyp] > 0.99, c
    assert sum(c.p) == pytest.approx(1.0)


def test_a_look_that_sees_nothing_lowers_the_belief() -> None:
    world = make_world({"current": {"speed": 0.0}, "sensor": {"false_alarm_rate": 0.0}}, [],
                       start=(X, Y))
    near = believe(world, "target", X + 10.0, Y, p=0.6)
    far = believe(world, "target", X + 200.0, Y, p=0.6)
    before = list(near.p)
    world.sensor.looks += 1
    world.sensor.update(X, Y, [])
    pd = SensorParams().p_detect(10.0)
    # P(empty) gains by the ratio 1 / (1 - p_d); the physical hypotheses share the rest
    expected_empty = before[EMPTY] / (before[EMPTY] + (1 - before[EMPTY]) * (1 - pd))
    assert near.p[EMPTY] == pytest.approx(expected_empty)
    assert near.p[TARGET_H] < before[TARGET_H]
    assert far.p == pytest.approx([0.1, 0.1, 0.6, 0.1, 0.1])


def test_a_detection_updates_with_the_confusion_likelihoods() -> None:
    world = make_world({"current": {"speed": 0.0}}, [], start=(X, Y))
    c = believe(world, "target", X + 20.0, Y, p=0.2)  # 0.2 each
    before = list(c.p)
    world.sensor.looks += 1
    world.sensor.update(X, Y, [(X + 20.0, Y, 1, 0)])  # labelled "target"
    s = world.params.sensor
    pd = s.p_detect(20.0)
    qfa = s.false_alarm_rate / s.max_range ** 2 * world.params.belief.gate ** 2 / 3
    like = [qfa, pd * s.confusion[CLUTTER][1], pd * s.confusion[TARGET][1],
            pd * s.confusion[MINE][1], pd * s.confusion[OBJECT][1]]
    post = [a * b for a, b in zip(before, like, strict=True)]
    assert c.p == pytest.approx([v / sum(post) for v in post])
    assert c.hits == 2


def test_false_alarm_contacts_fade_and_are_forgotten() -> None:
    world = make_world({"current": {"speed": 0.0}, "sensor": {"false_alarm_rate": 0.0}}, [],
                       start=(X, Y))
    ghost = believe(world, "mine", X + 10.0, Y, p=0.7)
    for _ in range(20):
        world.sense()
    assert ghost not in world.sensor.contacts
    assert not world.believed.mines()


def test_zero_range_sensor_sees_nothing() -> None:
    world = make_world({"sensor": {"max_range": 0, "false_alarm_rate": 1.0}},
                       [("target", X, Y)], start=(X, Y))
    for _ in range(50):
        world.sense()
    assert world.sensor.contacts == [] and world.sensor.detections == 0
