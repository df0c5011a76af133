"""Navigation drift (``navigation.model: dead_reckoning``): the estimate's error statistics,
GPS fixes at the surface, contacts in the estimated frame, the pilot steering the estimate,
physics and rewards on the truth, parameters, determinism."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest
import yaml
from marine_helpers import QUIET, VehicleStub, believe, make_world, merge, place

from bt_search.errors import ScenarioError
from marine_sim.dynamics.current import CurrentField
from marine_sim.dynamics.navigation import DeadReckoning
from marine_sim.params import KINDS, CurrentParams, NavigationParams, parse_params
from marine_sim.task import make_task
from marine_sim.trace import TraceRecorder
from marine_sim.world import World

ROOT = pathlib.Path(__file__).resolve().parents[2]
with open(ROOT / "scenarios" / "marine-classic.yaml", encoding="utf-8") as _f:
    FAMILY = yaml.safe_load(_f)["task_params"]
DRIFT = {"model": "dead_reckoning"}
FAMILY_DRIFT = merge(FAMILY, {"navigation": DRIFT})
"""The default family with the navigation drifting (defaults)."""


def _nav(**keys: object) -> dict[str, object]:
    return {"navigation": {"model": "dead_reckoning", **keys}}


_STILL = CurrentField(CurrentParams(speed=0.0), 600.0, 600.0)


# --- the drift's statistics ----------------------------------------------------------------
def test_the_random_walk_variance_grows_as_rate_squared_times_time() -> None:
    """Per axis, var(e(t)) = q^2 t: over M runs the sample variance is within 5 standard
    errors (var * sqrt(2 / (M - 1))) of it at two times, and the mean within 5 of 0."""
    q, dt, m_runs = 0.5, 2.0, 2000
    params = NavigationParams(model="dead_reckoning", random_walk=q, unmodelled_current=0.0)
    times = (100.0, 400.0)
    errs: dict[float, list[float]] = {t: [] for t in times}
    vehicle = VehicleStub()
    for seed in range(m_runs):
        nav = DeadReckoning(params, _STILL, np.random.default_rng(seed))
        t = 0.0
        while t < times[-1]:
            t += dt
            ex, ey = nav.update(t, 0.0, 0.0, vehicle)  # type: ignore[arg-type]
            if t in errs:
                errs[t] += [ex, ey]
    for t, e in errs.items():
        a = np.asarray(e)
        want = q * q * t
        n = len(a)
        assert abs(a.var(ddof=1) - want) <= 5 * want * math.sqrt(2 / (n - 1)), (t, a.var())
        assert abs(a.mean()) <= 5 * math.sqrt(want / n)


def test_the_unmodelled_current_biases_the_estimate_against_the_flow() -> None:
    """No random walk, a uniform current c: the error is -m c t exactly (up to rounding),
    whatever the vehicle does; the estimate lags the current's push."""
    world = make_world(merge({"current": {"speed": 0.5, "direction_deg": 0.0},
                              "sensor": {"max_range": 0}},
                             _nav(random_walk=0.0, unmodelled_current=0.2)),
                       start=(300.0, 300.0))
    for _ in range(50):
        world.sense()
        world.step_physics(world.params.steps_per_tick)
    world.sense()
    t = world.time
    assert t == pytest.approx(100.0)
    assert world.x - world.true_x == pytest.approx(-0.2 * 0.5 * t, abs=1e-9)
    assert world.y - world.true_y == pytest.approx(0.0, abs=1e-9)
    assert 0.8 * 0.5 * t < world.true_x - 300.0 <= 0.5 * t  # it drifted with the water


def test_no_drift_when_exact() -> None:
    task = make_task(FAMILY)
    rec = TraceRecorder()
    result = task.episode(task.manual_tree, 100000, recorder=rec)
    assert all(f.est_x == f.x and f.est_y == f.y for f in rec.frames)
    assert not any(k.startswith("nav") or k == "failed_deliveries" for k in result.info)
    assert task.world(100000).nav is None


# --- GPS fixes at the surface ---------------------------------------------------------------
def _tick(world: World) -> None:
    world.sense()
    world.step_physics(world.params.steps_per_tick)


def test_a_fix_resets_the_estimate_after_fix_time_at_the_surface_and_not_before() -> None:
    fix, gps = 12.0, 0.5
    world = make_world(merge(QUIET, _nav(random_walk=1.0, fix_time_s=fix, gps_sigma=gps)),
                       start=(300.0, 300.0))
    nav = world.nav
    assert nav is not None
    for _ in range(40):
        _tick(world)
    drifted = math.hypot(nav.ex, nav.ey)
    assert drifted > 5 * gps  # 80 s of a 1 m/sqrt(s) walk: ~13 m
    world.vehicle.surface()
    surfaced = None
    while True:
        world.sense()
        if world.vehicle.at_surface and surfaced is None:
            surfaced = world.time
        if surfaced is not None and world.time - surfaced >= fix - 1e-9:
            break
        assert nav.fixes == 0 and not nav.fixed, world.time  # not before fix_time
        world.step_physics(world.params.steps_per_tick)
    assert nav.fixes == 1 and nav.fixed
    assert max(abs(nav.ex), abs(nav.ey)) <= 5 * gps
    assert world.x - world.true_x == pytest.approx(nav.ex, abs=1e-9)
    assert world.y - world.true_y == pytest.approx(nav.ey, abs=1e-9)
    held = (nav.ex, nav.ey)
    for _ in range(5):  # held while at the surface
        _tick(world)
        assert (nav.ex, nav.ey) == held and nav.fixes == 1
    world.vehicle.dive()
    for _ in range(5):
        _tick(world)
    assert (nav.ex, nav.ey) != held and not nav.fixed  # drifting again
    assert world.info()["nav_fixes"] == 1


def test_the_fix_error_has_the_gps_variance() -> None:
    gps, m_runs = 2.0, 2000
    params = NavigationParams(model="dead_reckoning", random_walk=3.0, fix_time_s=0.0,
                              gps_sigma=gps)
    e = []
    for seed in range(m_runs):
        nav = DeadReckoning(params, _STILL, np.random.default_rng(seed))
        nav.update(2.0, 0.0, 0.0, VehicleStub())  # type: ignore[arg-type]
        e += nav.update(4.0, 0.0, 0.0, VehicleStub(at_surface=True))  # type: ignore[arg-type]
    a = np.asarray(e)
    assert abs(a.var(ddof=1) - gps * gps) <= 5 * gps * gps * math.sqrt(2 / (len(a) - 1))


def test_a_tree_that_never_surfaces_never_gets_a_fix() -> None:
    task = make_task(FAMILY_DRIFT)
    never = "? ( -> ( (mine_found) [disarm] ) -> ( [coverage] ) )"
    from bt_search.tree.model import parse
    info = task.episode(parse(never), 100000).info
    assert info["nav_fixes"] == 0 and info["nav_error_max"] > 0.0


# --- what is estimated, what is true --------------------------------------------------------
_SHARP = {"current": {"speed": 0.0},
          "sensor": {"max_range": 50, "r0": 1e6, "p_max": 1.0, "false_alarm_rate": 0.0,
                     "sigma": 0.0, "sigma_per_m": 0.0}}
"""A sonar that sees everything within 50 m exactly where it is."""


@pytest.mark.parametrize("offset", [(7.0, -4.0), (0.0, -30.0)])
def test_contacts_are_recorded_in_the_estimated_frame(offset: tuple[float, float]) -> None:
    """A known error: the detection (and the contact) lie shifted by it; the look is taken
    from the true position (with (0, -30) the estimate is 70 m from the target, out of
    range, yet the target is seen)."""
    world = make_world(merge(_SHARP, _nav(random_walk=0.0, unmodelled_current=0.0)),
                       [("target", 300.0, 300.0)], start=(300.0, 260.0))
    assert world.nav is not None
    world.nav.ex, world.nav.ey = offset
    world.sense()
    (dx, dy, _, kind), = world.sensor.last_detections
    assert (dx, dy, kind) == (300.0 + offset[0], 300.0 + offset[1], KINDS.index("target"))
    (c,) = world.sensor.contacts
    assert (c.x, c.y) == (dx, dy)
    assert (world.x, world.y) == (300.0 + offset[0], 260.0 + offset[1])
    assert (world.true_x, world.true_y) == (300.0, 260.0)


def test_a_contact_remembers_the_error_its_detections_were_recorded_with() -> None:
    """Two looks at a target under two known errors: the contact lies at the mean of the two
    shifted detections, its ``sx, sy`` at the mean of the two errors (equal weights), so
    its estimate less them is the target (what the calibration's *real* is judged on)."""
    world = make_world(merge(_SHARP, _nav(random_walk=0.0, unmodelled_current=0.0)),
                       [("target", 300.0, 300.0)], start=(300.0, 260.0))
    assert world.nav is not None
    for offset in ((3.0, -2.0), (-2.0, 4.0)):
        world.nav.ex, world.nav.ey = offset
        world.sense()
    (c,) = world.sensor.contacts
    assert c.hits == 2
    assert (c.x, c.y) == pytest.approx((300.5, 301.0))
    assert (c.sx, c.sy) == pytest.approx((0.5, 1.0))
    assert (c.x - c.sx, c.y - c.sy) == pytest.approx((300.0, 300.0))


def _steer(task_params: dict[str, object], offset: tuple[float, float] | None,
           goal: tuple[float, float]) -> World:
    world = make_world(task_params, start=(250.0, 250.0))
    if offset is not None:
        assert world.nav is not None
        world.nav.ex, world.nav.ey = offset
    world.vehicle.command(object(), [goal])
    for _ in range(120):
        _tick(world)
    world.sense()
    return world


def test_the_pilot_steers_the_estimate_to_the_waypoint() -> None:
    """Exact: the vehicle ends at the waypoint; with a (frozen) error e the estimate ends
    there and the truth at waypoint - e, within the same tolerance."""
    goal, e, tol = (400.0, 330.0), (15.0, -10.0), 1.0
    ref = _steer(QUIET, None, goal)
    assert math.dist((ref.true_x, ref.true_y), goal) <= tol
    world = _steer(merge(QUIET, _nav(random_walk=0.0, unmodelled_current=0.0)), e, goal)
    assert math.dist((world.x, world.y), goal) <= tol
    assert math.dist((world.true_x, world.true_y), (goal[0] - e[0], goal[1] - e[1])) <= tol


def test_reach_and_comms_use_the_truth() -> None:
    params = merge(QUIET, _nav(random_walk=0.0, unmodelled_current=0.0))
    world = make_world(params, [("object", 100.0, 100.0)], start=(100.0, 100.0))
    assert world.nav is not None
    world.nav.ex = 30.0  # believes it is at (130, 100), where it recorded the object too
    world.sense()
    assert world.distance_to(130.0, 100.0) == 0.0
    assert world.pick_up(believe(world, "object", 130.0, 100.0))  # truly there: picked up
    world2 = make_world(params, [("object", 100.0, 100.0)], start=(70.0, 100.0))
    assert world2.nav is not None
    world2.nav.ex = 30.0  # believes it is on the object, truly 30 m off
    world2.sense()
    assert world2.distance_to(100.0, 100.0) == 0.0
    assert not world2.pick_up(believe(world2, "object", 100.0, 100.0))
    # comms: truly in range counts, not believed in range
    comms = world.params.comms
    place(world, comms.x, comms.y + comms.radius + 5.0)  # truly outside
    world.nav.ey = -10.0
    world.sense()
    assert world.distance_to(comms.x, comms.y) < comms.radius and not world.in_comms()


def test_delivery_needs_the_true_drop_off() -> None:
    params = merge(QUIET, _nav(random_walk=0.0, unmodelled_current=0.0))
    world = make_world(params, [("object", 100.0, 100.0)], start=(100.0, 100.0))
    assert world.pick_up(believe(world, "object", 100.0, 100.0))
    z = world.params.drop_off
    assert world.nav is not None
    place(world, z.x - 40.0, z.y)
    world.nav.ex = 40.0  # believes it is at the drop-off
    world.sense()
    assert world.distance_to(z.x, z.y) == 0.0
    assert not world.deliver() and world.info()["failed_deliveries"] == 1
    place(world, z.x, z.y)
    world.nav.ex = 0.0
    world.sense()
    assert world.deliver() and world.deliveries == 1


# --- parameters -----------------------------------------------------------------------------
def test_the_defaults_and_a_dead_reckoning_section() -> None:
    assert parse_params({}).navigation == NavigationParams()
    assert not NavigationParams().drifts
    p = parse_params(_nav(random_walk=0.1, unmodelled_current=0.5, fix_time_s=30,
                          gps_sigma=3)).navigation
    assert p == NavigationParams("dead_reckoning", 0.1, 0.5, 30.0, 3.0) and p.drifts


def test_ranged_drift_rates_are_drawn_per_world() -> None:
    task = make_task(_nav(random_walk=[0.1, 0.3], unmodelled_current=[0.0, 0.4]))
    a, b = task.plan(1)[0].navigation, task.plan(2)[0].navigation
    assert a != b
    for n in (a, b):
        assert 0.1 <= n.random_walk <= 0.3 and 0.0 <= n.unmodelled_current <= 0.4


@pytest.mark.parametrize(("section", "match"), [
    ({"model": "gps"}, r"^task_params\.navigation\.model: "),
    ({"random_walk": 0.3}, r"^task_params\.navigation\.random_walk: only with navigation"),
    ({"model": "exact", "fix_time_s": 5}, r"^task_params\.navigation\.fix_time_s: only with"),
    ({"model": "dead_reckoning", "random_walk": -1},
     r"^task_params\.navigation\.random_walk: expected"),
    ({"model": "dead_reckoning", "unmodelled_current": 1.5},
     r"^task_params\.navigation\.unmodelled_current: expected"),
    ({"model": "dead_reckoning", "fix_time_s": -2},
     r"^task_params\.navigation\.fix_time_s: expected"),
    ({"model": "dead_reckoning", "gps_sigma": "big"},
     r"^task_params\.navigation\.gps_sigma: expected"),
    ({"model": "dead_reckoning", "drift": 1}, r"^task_params\.navigation"),
])
def test_bad_navigation_is_refused_in_one_line(section: dict[str, object], match: str) -> None:
    with pytest.raises(ScenarioError, match=match) as err:
        make_task({"navigation": section})
    assert "\n" not in str(err.value)


# --- determinism --------------------------------------------------------------------------
def test_same_seed_same_episode_and_the_drift_changes_it() -> None:
    task = make_task(FAMILY_DRIFT)
    a = task.episode(task.manual_tree, 100002)
    b = make_task(FAMILY_DRIFT).episode(task.manual_tree, 100002)
    assert a == b
    assert a.info["nav_error_max"] > 0.0
    exact = make_task(FAMILY).episode(task.manual_tree, 100002)
    assert exact.info["distance"] != a.info["distance"]


@pytest.mark.parametrize("seed", [100000, 100001])
def test_the_three_runtimes_agree_tick_by_tick_with_drift(seed: int) -> None:
    pytest.importorskip("behaviortreepy")
    task = make_task(FAMILY_DRIFT)
    traces = []
    for runtime in ("fast", "py_trees", "btcpp"):
        rec = TraceRecorder()
        result = task.episode(task.manual_tree, seed, runtime=runtime, recorder=rec)
        traces.append((rec.frames, result))
    (fast, rf), (ref, rp), (engine, re) = traces
    assert rf == rp == re
    assert any(f.est_x != f.x for f in fast)
    for i, (a, b, c) in enumerate(zip(fast, ref, engine, strict=True)):
        assert a == b == c, f"tick {i} differs"


def test_dead_reckoning_without_error_sources_is_the_exact_episode() -> None:
    """Zero rates and a perfect GPS: the estimate is the truth, so the episode is the exact
    one tick by tick (only the info gains the navigation's figures)."""
    zero = merge(FAMILY, _nav(random_walk=0.0, unmodelled_current=0.0, gps_sigma=0.0))
    runs = []
    for params in (FAMILY, zero):
        task = make_task(params)
        rec = TraceRecorder()
        runs.append((task.episode(task.manual_tree, 100001, recorder=rec), rec.frames))
    (exact, fe), (dr, fd) = runs
    assert fe == fd and exact.reward == dr.reward
    assert {k: v for k, v in dr.info.items() if k in exact.info} == exact.info
    assert dr.info["nav_error_max"] == 0.0
