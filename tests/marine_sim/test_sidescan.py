"""The side-scan sonar (``sensor.model: side_scan``): swath geometry, strips that tile the
seabed, detection falling with range, correlated looks in the belief, the parameters'
checks, lanes one swath apart, and whole episodes on a scenario that opts in."""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest
from marine_helpers import believe, make_world, tick_once

from bt_search.errors import ScenarioError
from bt_search.runtime.leaf import Status
from bt_search.scenario.loader import load_scenario
from bt_search.tree.model import Kind
from marine_sim.behaviours import leaf_factory
from marine_sim.map.sweep import lanes
from marine_sim.params import parse_params
from marine_sim.sensing.contacts import EMPTY, TARGET_H
from marine_sim.sensing.sidescan import SideScanSensor
from marine_sim.sensing.swath import Strip
from marine_sim.task import MarineTask
from marine_sim.world import World

X, Y = 300.0, 300.0
SIDE = {"model": "side_scan"}
SCENARIO = Path(__file__).resolve().parent / "scenarios" / "marine-sidescan.yaml"


def _world(entities: Sequence[tuple[str, float, float]] = (), **sensor: object) -> World:
    params = {"sensor": {**SIDE, "false_alarm_rate": 0.0, **sensor}, "current": {"speed": 0.0}}
    return make_world(params, entities, seed=5, start=(X, Y))


def _east(x0: float = X - 5.0, x1: float = X, y: float = Y, gap: float = 4.0,
          rmax: float = 40.0) -> Strip:
    """The strip of a ping at ``(x1, y)`` heading east after one at ``(x0, y)``."""
    return Strip.between(x0, y, 0.0, x1, y, 0.0, gap, rmax)


def _ping(world: World, x: float, y: float, vx: float, vy: float, heading: float) -> bool:
    """Put the vehicle at ``(x, y)`` with ground velocity ``(vx, vy)`` and ``heading`` and
    let the sensor ping (2 s after its last ping; the band reads the distance between the
    pings)."""
    body = world.vehicle.body
    body.position = (x, y)
    body.velocity = (vx, vy)
    body.angle = heading
    world.space.reindex_shapes_for_body(body)
    world.x, world.y = x, y
    world.time += world.params.tick_period_s
    return world.sensor.look(x, y, world.entities, world.time)


def _pass(world: World, y: float, x0: float, x1: float, speed: float = 2.5) -> None:
    """A straight eastward pass along ``y`` from ``x0`` to ``x1``, one ping per tick."""
    step = speed * world.params.tick_period_s
    for k in range(int((x1 - x0) / step) + 1):
        _ping(world, x0 + k * step, y, speed, 0.0, 0.0)


# --- geometry ---------------------------------------------------------------------------------
def test_the_strip_holds_the_swath_on_both_sides_and_nothing_in_the_gap_or_beyond() -> None:
    strip = _east()
    assert strip.offset(X - 2.0, Y + 20.0) == pytest.approx(20.0)  # port
    assert strip.offset(X - 2.0, Y - 20.0) == pytest.approx(-20.0)  # starboard
    for dy in (0.0, 2.0, -3.9, 4.0, -4.0, 40.01, -41.0, 60.0):  # nadir gap, beyond range
        assert math.isnan(strip.offset(X - 2.0, Y + dy)), dy
    assert math.isnan(strip.offset(X + 1.0, Y + 20.0))  # ahead: the next strip's
    assert math.isnan(strip.offset(X - 6.0, Y + 20.0))  # behind: the previous one's
    assert strip.area == pytest.approx(2 * 36.0 * 5.0)


@pytest.mark.parametrize("crab_deg", [0.0, 14.0, -25.0])
def test_strips_of_a_straight_pass_tile_the_seabed(crab_deg: float) -> None:
    """Every point beside a straight leg lies in exactly one ping's strip (crabbing too: the
    beams are across the heading, the track is not)."""
    rng = np.random.default_rng(1)
    h = math.radians(crab_deg)
    poses = [(100.0 + 4.7 * k, 200.0, h) for k in range(60)]
    strips = [Strip.between(*a, *b, 4.0, 40.0) for a, b in itertools.pairwise(poses)]
    inside = 0
    for px, py in zip(rng.uniform(150.0, 330.0, 3000), rng.uniform(155.0, 245.0, 3000),
                      strict=True):
        hits = [s for s in strips if s.offset(px, py) == s.offset(px, py)]
        # the ground range at which the beam line (across the heading) crosses the point
        across = abs(py - 200.0) / math.cos(h)
        if 4.0 + 1e-6 < across <= 40.0 - 1e-6:
            assert len(hits) == 1, (px, py, len(hits))
            inside += 1
        elif not 4.0 - 1e-6 < across <= 40.0 + 1e-6:
            assert not hits, (px, py)
    assert inside > 1000


def test_strips_of_a_steady_turn_tile_its_outer_side() -> None:
    """On a circle (30 degrees between pings: 15 deg/s, half this vehicle's turn rate) the
    beams sweep the outer side like the spokes of a wheel: each point once."""
    rho, step = 6.0, math.radians(30.0)
    poses = [(300.0 + rho * math.cos(k * step), 300.0 + rho * math.sin(k * step),
              k * step + math.pi / 2) for k in range(12)]
    strips = [Strip.between(*a, *b, 4.0, 40.0) for a, b in itertools.pairwise(poses)]
    rng = np.random.default_rng(2)
    for _ in range(2000):
        d = rho + rng.uniform(4.0 + 3.0, 40.0 - 3.0)  # ground range within the swath
        phi = rng.uniform(0.2, 11 * step - 0.2)  # within the arc
        px, py = 300.0 + d * math.cos(phi), 300.0 + d * math.sin(phi)
        hits = [s for s in strips if s.offset(px, py) == s.offset(px, py)]
        assert len(hits) == 1, (d, phi)
        assert hits[0].offset(px, py) < 0.0  # starboard: the outer side of a left turn


def test_detection_probability_falls_with_range_and_grazing_angle() -> None:
    s = parse_params({"sensor": SIDE}).sensor
    rs = np.linspace(4.01, 40.0, 400)
    ps = [s.p_side(float(r)) for r in rs]
    assert all(a >= b for a, b in itertools.pairwise(ps))
    assert ps[0] > 0.85 and 0.3 < ps[-1] < 0.5
    assert s.p_side(4.0) == 0.0 and s.p_side(40.01) == 0.0 and s.p_side(2.0) == 0.0
    # the formula: range term times grazing term (psi = atan(altitude / r))
    r = 30.0
    psi = math.atan(4.0 / r)
    assert s.p_side(r) == pytest.approx(0.9 * math.exp(-(r / 60.0) ** 2)
                                        * math.sin(psi) / math.sin(math.radians(8.0)))
    assert s.p_detect(r) == s.p_side(r)
    flat = parse_params({"sensor": {**SIDE, "grazing_deg": 0}}).sensor
    assert flat.p_side(r) == pytest.approx(0.9 * math.exp(-(r / 60.0) ** 2))


@pytest.mark.parametrize("r", [6.0, 15.0, 30.0, 39.0])
def test_detection_rate_in_the_strip_matches_p_side(r: float) -> None:
    world = _world([("target", X - 2.0, Y + r)])
    sensor = world.sensor
    assert isinstance(sensor, SideScanSensor)
    n = 3000
    hits = sum(len(sensor.sample_strip(_east(), world.entities)) for _ in range(n))
    p = world.params.sensor.p_side(r)
    assert abs(hits / n - p) <= 4 * math.sqrt(p * (1 - p) / n)


def test_no_detection_in_the_gap_beyond_range_or_ahead_and_both_sides_detected() -> None:
    ents = [("target", X - 2.0, Y + 2.0), ("mine", X - 2.0, Y - 3.5), ("object", X - 2.0, Y + 41),
            ("target", X + 3.0, Y + 20.0), ("mine", X - 2.0, Y + 10.0),
            ("object", X - 2.0, Y - 10.0)]
    world = _world(ents, p_max=1.0, grazing_deg=0, r0=1e6)
    sensor = world.sensor
    assert isinstance(sensor, SideScanSensor)
    seen = [d for _ in range(200) for d in sensor.sample_strip(_east(), world.entities)]
    assert len(seen) == 400
    assert {d[3] for d in seen} == {1, 2}  # the mine to port, the object to starboard
    assert sum(d[3] == 1 and d[1] > Y for d in seen) == 200  # port: north of an eastward track
    assert sum(d[3] == 2 and d[1] < Y for d in seen) == 200


def test_false_alarms_fall_uniformly_over_the_strip() -> None:
    world = make_world({"sensor": {**SIDE, "false_alarm_rate": 0.5}, "current": {"speed": 0}},
                       [], seed=3, start=(X, Y))
    sensor = world.sensor
    assert isinstance(sensor, SideScanSensor)
    strip = _east()
    n = 4000
    dets = [d for _ in range(n) for d in sensor.sample_strip(strip, world.entities)]
    assert abs(len(dets) / n - 0.5) <= 4 * math.sqrt(0.5 / n)
    assert all(d[3] == -1 and d[2] in (1, 2, 3) for d in dets)
    assert all(X - 5.0 <= d[0] <= X and 4.0 <= abs(d[1] - Y) <= 40.0 for d in dets)
    port = sum(d[1] > Y for d in dets)
    assert abs(port / len(dets) - 0.5) <= 4 * math.sqrt(0.25 / len(dets))
    near = sum(abs(d[1] - Y) <= 22.0 for d in dets)  # the inner half of each side
    assert abs(near / len(dets) - 0.5) <= 4 * math.sqrt(0.25 / len(dets))


def test_it_pings_only_submerged_and_in_the_survey_band() -> None:
    world = _world([("target", X, Y + 15.0)], p_max=1.0, grazing_deg=0, r0=1e6)
    sensor = world.sensor
    assert isinstance(sensor, SideScanSensor)
    for speed in (0.2, 0.45, 3.1, 5.0):  # ground speed outside [0.5, 3.0] m/s: no looks
        _ping(world, X - 2.0 * speed + 0.5, Y, speed, 0.0, 0.0)
        _ping(world, X + 0.5, Y, speed, 0.0, 0.0)  # the strip holds the target
        assert sensor.looks == 0 and sensor.strip is None, speed
    # in the band, crabbing (the heading 20 degrees off the track): the beams still sweep it
    world.time += 10.0  # (a break: the next ping starts a new chain)
    _ping(world, X + 1.0, Y, 2.5, 0.0, math.radians(20.0))  # the beam line is skewed: it
    _ping(world, X + 6.0, Y, 2.5, 0.0, math.radians(20.0))  # crosses the target 5.5 m later
    assert sensor.looks == 1 and len(sensor.last_detections) == 1
    # at the surface the world takes no look, and the chain breaks
    world.vehicle.depth = 0.0
    world.time += 2.0
    world.sense()
    assert sensor.looks == 1
    world.vehicle.depth = 1.0
    _ping(world, X + 11.0, Y, 2.5, 0.0, 0.0)
    assert sensor.looks == 1  # the first ping after the surface only restarts the chain
    _ping(world, X + 16.0, Y, 2.5, 0.0, 0.0)
    assert sensor.looks == 2


# --- correlated looks ------------------------------------------------------------------------
def _spot_world() -> tuple[World, SideScanSensor]:
    world = _world()
    sensor = world.sensor
    assert isinstance(sensor, SideScanSensor)
    return world, sensor


def _detect(sensor: SideScanSensor, strip: Strip, at: tuple[float, float]) -> None:
    sensor.strip = strip
    sensor.looks += 1
    sensor.update_strip(strip, [(at[0], at[1], 1, 0)])  # labelled "target"


def test_n_looks_of_one_spot_in_one_pass_move_the_belief_like_one() -> None:
    spot = (X - 2.0, Y + 15.0)
    once_world, once = _spot_world()
    c1 = believe(once_world, "target", *spot, p=0.2)
    _detect(once, _east(), spot)
    many_world, many = _spot_world()
    cn = believe(many_world, "target", *spot, p=0.2)
    for k in range(8):  # eight pings of the spot from the same aspect (a slow turn, say)
        _detect(many, _east(X - 5.0 + 0.01 * k, X + 0.01 * k), spot)
    assert cn.p == c1.p
    assert cn.hits == 9 and c1.hits == 2
    assert c1.p[TARGET_H] > 0.2
    # a second pass from the other side (westward, the spot to port: the beam looks south)
    _detect(many, Strip.between(X + 3.0, Y + 30.0, math.pi, X - 2.0, Y + 30.0, math.pi, 4.0,
                                40.0),
            spot)
    assert cn.p[TARGET_H] > c1.p[TARGET_H] + 0.05


def test_a_miss_and_then_a_detection_in_one_pass_count_as_one_detection() -> None:
    spot = (X - 2.0, Y + 15.0)
    ref_world, ref = _spot_world()
    c_ref = believe(ref_world, "target", *spot, p=0.2)
    _detect(ref, _east(), spot)
    world, sensor = _spot_world()
    c = believe(world, "target", *spot, p=0.2)
    sensor.looks += 1
    first = _east()
    sensor.strip = first
    sensor.update_strip(first, [])  # the spot in the strip, not detected
    assert c.p[EMPTY] > 0.2
    _detect(sensor, _east(X - 4.99, X + 0.01), spot)  # the echo in the next ping
    assert c.p == pytest.approx(c_ref.p, rel=1e-12)
    sensor.looks += 1
    again = _east(X - 4.98, X + 0.02)
    sensor.strip = again
    sensor.update_strip(again, [])  # and more misses from the same aspect change nothing
    assert c.p == pytest.approx(c_ref.p, rel=1e-12)


def test_a_change_of_range_is_a_new_observation() -> None:
    spot = (X - 2.0, Y + 15.0)
    world, sensor = _spot_world()
    c = believe(world, "target", *spot, p=0.2)
    _detect(sensor, _east(), spot)
    after_one = list(c.p)
    _detect(sensor, _east(y=Y + 8.0), spot)  # 7 m from the spot: < range_step, same aspect
    assert c.p == after_one
    _detect(sensor, _east(y=Y - 10.0), spot)  # 25 m: 10 m further out
    assert c.p[TARGET_H] > after_one[TARGET_H]


@pytest.mark.parametrize("speed", [0.6, 2.5, 2.9])
def test_a_straight_pass_sees_each_thing_in_exactly_one_ping(speed: float) -> None:
    world = _world([("target", X + 40.0, Y + 15.0), ("mine", X + 81.3, Y - 25.0),
                    ("object", X + 60.0, Y + 2.0)], p_max=1.0, grazing_deg=0, r0=1e6)
    _pass(world, Y, X - 30.0, X + 150.0, speed)
    sensor = world.sensor
    assert sensor.looks >= int(180 / (2 * speed))
    assert sensor.detections == 2  # the target and the mine once each; the object is below
    assert sorted(c.hits for c in sensor.contacts) == [1, 1]


# --- coverage ---------------------------------------------------------------------------------
def test_lanes_are_one_side_scan_swath_apart_and_cover_the_nadir_gaps() -> None:
    p = parse_params({"sensor": SIDE, "coverage": {"pattern": "lanes"}})
    assert p.coverage.swath == pytest.approx(40.0 - 4.0)
    disc = parse_params({"coverage": {"pattern": "lanes"}})
    assert disc.coverage.swath == pytest.approx(80.0)
    pts = lanes(p.width, p.height, p.entities.margin, p.coverage.swath, (300.0, 30.0))
    ys = sorted({y for _, y in pts})
    assert max(b - a for a, b in itertools.pairwise(ys)) <= 36.0 + 1e-9
    for y in np.linspace(30.0, 570.0, 1081):  # every y is in some lane's swath, off its gap
        assert any(4.0 < abs(y - ly) <= 40.0 for ly in ys), y
    # each lane's nadir gap lies in both neighbours' swaths
    for a, b, c in zip(ys, ys[1:], ys[2:], strict=False):
        assert 4.0 < b - a and b + 4.0 - a <= 40.0 and c - (b - 4.0) <= 40.0


# --- parameters -------------------------------------------------------------------------------
@pytest.mark.parametrize("sensor,message", [
    ({"model": "sidescan"}, r"^task_params\.sensor\.model: .*side_scan"),
    ({**SIDE, "nadir_gap": 40}, r"^task_params\.sensor\.nadir_gap: expected a number < "
                                r"sensor\.max_range \(40\), got 40$"),
    ({**SIDE, "max_range": 20, "nadir_gap": 25}, r"^task_params\.sensor\.nadir_gap: "),
    ({**SIDE, "speed_min": 2.0, "speed_max": 1.0}, r"^task_params\.sensor\.speed_min: expected "
                                                   r"a number <= sensor\.speed_max \(1\)"),
    ({"nadir_gap": 3}, r"^task_params\.sensor\.nadir_gap: only with sensor\.model: side_scan$"),
    ({"aspect_deg": 30}, r"^task_params\.sensor\.aspect_deg: only with sensor\.model: "),
    ({**SIDE, "altitude": 0}, r"^task_params\.sensor\.altitude: "),
    ({**SIDE, "aspect_deg": 200}, r"^task_params\.sensor\.aspect_deg: "),
])
def test_bad_side_scan_parameters_are_one_line_errors(sensor: dict, message: str) -> None:
    with pytest.raises(ScenarioError, match=message) as err:
        parse_params({"sensor": sensor})
    assert "\n" not in str(err.value)


def test_side_scan_defaults_and_the_disc_unchanged() -> None:
    s = parse_params({"sensor": SIDE}).sensor
    assert (s.model, s.max_range, s.r0, s.nadir_gap, s.altitude) == ("side_scan", 40, 60, 4, 4)
    assert (s.speed_min, s.speed_max, s.aspect_deg, s.range_step) == (0.5, 3.0, 45, 10)
    d = parse_params({}).sensor
    assert d == parse_params({"sensor": {"model": "disc"}}).sensor
    assert (d.model, d.max_range, d.r0) == ("disc", 70, 40)


def test_the_calibrated_prior_counts_the_strips_swept() -> None:
    world = make_world({"sensor": {**SIDE, "false_alarm_rate": 0.0}, "current": {"speed": 0},
                        "belief": {"model": "calibrated"}}, [], start=(X, Y))
    prior = world.sensor.prior
    assert prior.undetected(X - 2.0, Y + 15.0) == 1.0
    strip = _east()
    prior.swept(strip)
    p = world.params.sensor.p_side(15.0)
    assert prior.undetected(X - 2.0, Y + 15.0) == pytest.approx(1.0 - p)
    assert prior.undetected(X - 2.0, Y + 2.0) == 1.0  # the nadir gap
    assert prior.undetected(X + 2.0, Y + 15.0) == 1.0  # ahead of the ping


# --- inspection by passes -------------------------------------------------------------------
def test_go_to_likely_target_inspects_by_passes_abeam_from_new_aspects() -> None:
    """The side-scan is blind ahead and below: the inspection runs past the contact with it
    abeam, outside the nadir gap, first across the aspect it was seen from (a lane's, the
    beam looking north), then from the opposite side; each pass is a new observation."""
    sure = {**SIDE, "false_alarm_rate": 0.0, "p_max": 1.0, "grazing_deg": 0, "r0": 1e6}
    world = make_world({"sensor": sure, "current": {"speed": 0.0}, "belief": {"found": 0.9999}},
                       [("target", X, Y)], seed=2, start=(X, Y - 60.0), heading=math.pi / 2)
    c = believe(world, "target", X, Y, p=0.6)
    c.obs_ax, c.obs_ay, c.obs_r = 0.0, 1.0, 20.0  # seen from a lane to its south
    aspects: list[tuple[float, float]] = []
    assert isinstance(world.sensor, SideScanSensor)
    last = (c.obs_ax, c.obs_ay, c.obs_r)  # a new independent observation of c changes it
    leaf = leaf_factory(world)(Kind.ACTION, "go_to_likely_target")
    closest = math.inf
    status = Status.RUNNING
    for _ in range(400):
        status = tick_once(world, leaf)
        if (c.obs_ax, c.obs_ay, c.obs_r) != last:  # at most one ping a tick
            last = (c.obs_ax, c.obs_ay, c.obs_r)
            aspects.append((c.obs_ax, c.obs_ay))
        closest = min(closest, math.dist((world.x, world.y), (X, Y)))
        if status is not Status.RUNNING:
            break
    assert status is Status.SUCCESS and c.inspected
    assert closest > world.params.sensor.nadir_gap
    assert len(aspects) >= 2
    ax, ay = aspects[0]
    assert abs(ax) > 0.9  # across the lane's aspect: the beam looks east or west
    bx, by = aspects[1]
    assert ax * bx + ay * by < math.cos(math.radians(45.0))


# --- episodes ---------------------------------------------------------------------------------
def _episodes(path: Path, seeds: range, sensor: dict | None = None) -> list[dict[str, float]]:
    task = load_scenario(path).task
    if sensor is not None:
        task = MarineTask(dataclasses.replace(
            task.params, sensor=dataclasses.replace(task.params.sensor, **sensor)))
    return [dict(task.episode(task.manual_tree, seed).info) for seed in seeds]


def test_a_scenario_opting_in_runs_deterministic_episodes() -> None:
    first = _episodes(SCENARIO, range(100000, 100003))
    assert first == _episodes(SCENARIO, range(100000, 100003))
    assert all(info["looks"] > 300 for info in first)  # submerged, in the band, most ticks


def test_the_manual_tree_still_finds_and_reports_things_with_the_side_scan() -> None:
    """Against the same tree with the sonar off (which earns nothing): 30 worlds, the
    figure in docs/marine.md (0.93 measured; the bound leaves room for small changes of
    behaviour)."""
    seeds = range(100000, 100030)
    side = _episodes(SCENARIO, seeds)
    blind = _episodes(SCENARIO, seeds, {"max_range": 0})
    assert sum(i["reward"] for i in blind) == 0.0
    mean = sum(i["reward"] for i in side) / len(side)
    assert mean >= 0.5, mean
    assert sum(i["reward"] > 0 for i in side) >= 4  # earned in several worlds, not one
    assert sum(i["reports"] + i["disarms"] + i["deliveries"] for i in side) >= 4
