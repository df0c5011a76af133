"""Getting a fix on demand under navigation drift: the ``get_fix`` action, the ``fix_needed``
condition (the vehicle's own uncertainty), the ``fix_threshold_m`` key, the navigation group
and the manual design under drift, and the runtimes agreeing on trees that use them."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest
import yaml
from marine_helpers import QUIET, VehicleStub, make_world, merge, tick_once

from bt_search.errors import ScenarioError
from bt_search.runtime.leaf import Leaf, Status
from bt_search.scenario.loader import load_scenario, scenario_from_text
from bt_search.tree.model import Kind, parse
from marine_sim.behaviours import leaf_factory
from marine_sim.dynamics.current import CurrentField
from marine_sim.dynamics.navigation import DeadReckoning
from marine_sim.params import CurrentParams, NavigationParams
from marine_sim.task import (
    FIX_SUBTREE,
    GROUPS,
    MANUAL_TREE_INSPECTING_TEXT,
    MANUAL_TREE_TEXT,
    NAVIGATION_GROUP,
    make_task,
)
from marine_sim.trace import TraceRecorder
from marine_sim.world import World

S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING
ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIO = pathlib.Path(__file__).parent / "scenarios" / "marine-drift.yaml"
with open(ROOT / "scenarios" / "marine-classic.yaml", encoding="utf-8") as _f:
    FAMILY = yaml.safe_load(_f)["task_params"]
FAMILY_DRIFT = merge(FAMILY, {"navigation": {"model": "dead_reckoning"}})


def _nav(**keys: object) -> dict[str, object]:
    return {"navigation": {"model": "dead_reckoning", **keys}}


def _leaf(world: World, kind: Kind, name: str) -> Leaf:
    return leaf_factory(world)(kind, name)


def _run_until(world: World, leaf: Leaf, status: Status, limit: int = 200) -> list[Status]:
    out = []
    for _ in range(limit):
        out.append(tick_once(world, leaf))
        if out[-1] is status:
            return out
    raise AssertionError(f"no {status} in {limit} ticks")


# --- the vehicle's own uncertainty ----------------------------------------------------------


def test_the_uncertainty_is_gps_then_grows_as_the_formula() -> None:
    """u = sqrt(g^2 + q^2 tau + b^2): 0 at the start, g right after a fix, held while fixed,
    then the random walk's and the bias's terms (uniform 0.5 m/s current, m = 0.2: b = 0.1 tau)."""
    g, q, m = 2.0, 0.5, 0.2
    params = NavigationParams(model="dead_reckoning", random_walk=q, unmodelled_current=m,
                              fix_time_s=0.0, gps_sigma=g)
    current = CurrentField(CurrentParams(speed=0.5, direction_deg=30.0), 600.0, 600.0)
    nav = DeadReckoning(params, current, np.random.default_rng(1))
    assert nav.uncertainty == 0.0  # the surveyed start
    nav.update(10.0, 300.0, 300.0, VehicleStub())  # type: ignore[arg-type]
    assert nav.uncertainty == pytest.approx(math.sqrt(q * q * 10 + (m * 0.5 * 10) ** 2))
    nav.update(12.0, 300.0, 300.0, VehicleStub(at_surface=True))  # type: ignore[arg-type]
    assert nav.fixed and nav.uncertainty == pytest.approx(g)
    nav.update(30.0, 300.0, 300.0, VehicleStub(at_surface=True))  # type: ignore[arg-type]
    assert nav.uncertainty == pytest.approx(g)  # held while fixed
    t = 30.0
    for _ in range(20):
        t += 2.0
        nav.update(t, 300.0, 300.0, VehicleStub())  # type: ignore[arg-type]
    tau = 40.0
    assert nav.uncertainty == pytest.approx(math.sqrt(g * g + q * q * tau + (m * 0.5 * tau) ** 2))


def test_fix_needed_turns_true_when_the_random_walk_term_passes_the_threshold() -> None:
    """No current, q = 0.5 m/sqrt(s), threshold 10 m, no fix yet: u = 0.5 sqrt(t) > 10 once
    t > 400 s; ticks every 2 s: false at 400, true at 402 (hand-computed)."""
    world = make_world(merge(QUIET, _nav(random_walk=0.5, fix_threshold_m=10)),
                       start=(300.0, 300.0))
    cond = _leaf(world, Kind.CONDITION, "fix_needed")
    seen: dict[float, Status] = {}
    while world.time < 410.0:
        world.sense()
        seen[world.time] = cond.tick()
        world.step_physics(world.params.steps_per_tick)
    assert seen[0.0] is F and seen[400.0] is F and seen[402.0] is S
    assert all(v is F for t, v in seen.items() if t <= 400.0)
    assert all(v is S for t, v in seen.items() if t >= 402.0)


def test_fix_needed_turns_true_when_the_current_bias_passes_the_threshold() -> None:
    """A uniform 0.5 m/s current, m = 0.2, no random walk: u = b = 0.1 t > 9.1 once t > 91 s:
    false at 90, true at 92; a fix then makes it false again."""
    world = make_world(merge(merge(QUIET, {"current": {"speed": 0.5, "direction_deg": 90.0}}),
                             _nav(random_walk=0.0, unmodelled_current=0.2,
                                  fix_threshold_m=9.1)), start=(300.0, 200.0))
    cond = _leaf(world, Kind.CONDITION, "fix_needed")
    seen: dict[float, Status] = {}
    while world.time < 95.0:
        world.sense()
        seen[world.time] = cond.tick()
        world.step_physics(world.params.steps_per_tick)
    assert seen[90.0] is F and seen[92.0] is S
    fix = _leaf(world, Kind.ACTION, "get_fix")
    _run_until(world, fix, S)
    assert cond.tick() is F  # right after the fix: u = gps_sigma < threshold


def test_fix_needed_is_false_under_exact_navigation() -> None:
    world = make_world({"current": {"speed": 0.5}}, start=(300.0, 300.0))
    cond = _leaf(world, Kind.CONDITION, "fix_needed")
    for _ in range(300):
        world.sense()
        assert cond.tick() is F
        world.step_physics(world.params.steps_per_tick)


# --- get_fix ----------------------------------------------------------------------------------
def test_get_fix_surfaces_runs_until_the_fix_then_succeeds() -> None:
    fix_s = 10.0
    world = make_world(merge(merge(QUIET, {"current": {"speed": 0.3, "direction_deg": 0.0}}),
                             _nav(random_walk=0.5, unmodelled_current=0.0, fix_time_s=fix_s)),
                       start=(300.0, 300.0))
    nav = world.nav
    assert nav is not None and world.vehicle.submerged
    leaf = _leaf(world, Kind.ACTION, "get_fix")
    surfaced = None
    statuses = []
    while True:
        status = tick_once(world, leaf)
        statuses.append(status)
        if status is R:
            assert world.vehicle.depth_target == 0.0 and world.vehicle.owner is leaf
            assert world.running_action == "get_fix" and nav.fixes == 0
        if world.vehicle.at_surface and surfaced is None:
            surfaced = world.time
        if status is S:
            break
        assert len(statuses) < 100
    assert set(statuses[:-1]) == {R}
    assert surfaced is not None and world.time - surfaced >= fix_s - 1e-9
    assert nav.fixes == 1 and nav.fixed and world.vehicle.owner is None
    # it kept station where it came up (truly: a 0.3 m/s current pushed at it all along)
    assert math.hypot(world.true_x - 300.0, world.true_y - 300.0) < 10.0
    assert tick_once(world, leaf) is S  # fixed already: at once
    assert nav.fixes == 1
    cover = _leaf(world, Kind.ACTION, "coverage")  # the next action that needs depth dives
    for _ in range(15):
        tick_once(world, cover)
    assert world.vehicle.submerged and not nav.fixed


def test_get_fix_halted_mid_way_releases_the_vehicle_and_resumes_fresh() -> None:
    world = make_world(merge(QUIET, _nav(random_walk=0.5, fix_time_s=10.0)),
                       start=(300.0, 300.0))
    nav = world.nav
    assert nav is not None
    leaf = _leaf(world, Kind.ACTION, "get_fix")
    for _ in range(3):
        assert tick_once(world, leaf) is R
    leaf.halt()
    v = world.vehicle
    assert v.owner is None and v.waypoints == [] and not leaf.running  # type: ignore[attr-defined]
    assert v.depth_target == 0.0  # the depth is the next action's to command
    cover = _leaf(world, Kind.ACTION, "coverage")
    for _ in range(15):
        tick_once(world, cover)
    assert v.submerged and nav.fixes == 0 and v.owner is cover
    statuses = _run_until(world, leaf, S)  # ticked again: fresh, takes the pilot, fixes
    assert statuses[0] is R and nav.fixes == 1


def test_get_fix_under_exact_navigation_succeeds_at_once_without_surfacing() -> None:
    world = make_world(QUIET, start=(300.0, 300.0))
    leaf = _leaf(world, Kind.ACTION, "get_fix")
    for _ in range(5):
        assert tick_once(world, leaf) is S
    assert world.vehicle.depth_target == 1.0 and world.vehicle.submerged
    assert world.vehicle.owner is None


# --- the key ------------------------------------------------------------------------------
def test_the_threshold_key_and_its_default() -> None:
    assert NavigationParams().fix_threshold_m == 10.0
    assert make_task(_nav(fix_threshold_m=25)).params.navigation.fix_threshold_m == 25.0


@pytest.mark.parametrize(("section", "match"), [
    ({"model": "exact", "fix_threshold_m": 5},
     r"^task_params\.navigation\.fix_threshold_m: only with navigation\.model: dead_reckoning"),
    ({"model": "dead_reckoning", "fix_threshold_m": 0},
     r"^task_params\.navigation\.fix_threshold_m: expected"),
    ({"model": "dead_reckoning", "fix_threshold_m": "far"},
     r"^task_params\.navigation\.fix_threshold_m: expected"),
    ({"model": "dead_reckoning", "fix_threshold_m": 2.0},
     r"^task_params\.navigation\.fix_threshold_m: expected more than gps_sigma \(2 m"),
    ({"model": "dead_reckoning", "gps_sigma": 12},
     r"^task_params\.navigation\.fix_threshold_m: expected more than gps_sigma \(12 m"),
])
def test_a_bad_threshold_is_refused_in_one_line(section: dict[str, object], match: str) -> None:
    with pytest.raises(ScenarioError, match=match) as err:
        make_task({"navigation": section})
    assert "\n" not in str(err.value)


# --- groups and the manual design ---------------------------------------------------------------
def test_without_drift_the_groups_and_manual_trees_are_unchanged() -> None:
    for params, text in (({}, MANUAL_TREE_TEXT), (FAMILY, MANUAL_TREE_INSPECTING_TEXT),
                         ({"navigation": {"model": "exact"}}, MANUAL_TREE_TEXT)):
        task = make_task(params)
        assert task.groups == GROUPS
        assert task.manual_tree == parse(text)
        assert "fix" not in str(task.manual_tree)


def test_with_drift_the_manual_tree_gets_a_fix_first_and_the_group_is_offered() -> None:
    for params, text in ((_nav(), MANUAL_TREE_TEXT),
                         (FAMILY_DRIFT, MANUAL_TREE_INSPECTING_TEXT)):
        task = make_task(params)
        assert task.groups == (*GROUPS, NAVIGATION_GROUP)
        want = "? ( " + FIX_SUBTREE + text[len("? ( "):]
        assert task.manual_tree == parse(want)
        assert task.manual_tree.children[0] == parse(FIX_SUBTREE)
        # the rest is the design without drift, subtree for subtree
        assert task.manual_tree.children[1:] == parse(text).children


def test_the_drift_scenario_loads_with_the_navigation_group() -> None:
    sc = load_scenario(SCENARIO)
    assert sc.groups[-1] == NAVIGATION_GROUP
    assert "(fix_needed) [get_fix]" in str(sc.task.manual_tree)
    exact = SCENARIO.read_text(encoding="utf-8").replace(
        "navigation: {model: dead_reckoning}", "navigation: {model: exact}")
    with pytest.raises(ScenarioError, match=r"unknown action 'get_fix'"):
        scenario_from_text(exact)  # offered only when the navigation drifts


# --- the runtimes agree -----------------------------------------------------------------------
_HALTING = ("? ( -> ( (fix_needed) ! ( (at_surface) ) [get_fix] ) "
            "-> ( (mine_found) [disarm] ) -> ( [coverage] ) )")
"""get_fix is halted whenever the vehicle reaches the surface before its fix."""


@pytest.mark.parametrize(("text", "seed"), [("manual", 100003), (_HALTING, 100001)])
def test_the_three_runtimes_agree_tick_by_tick_with_fixes(text: str, seed: int) -> None:
    pytest.importorskip("behaviortreepy")
    task = make_task(merge(FAMILY_DRIFT, _nav(fix_threshold_m=6)))
    tree = task.manual_tree if text == "manual" else parse(text)
    traces = []
    for runtime in ("fast", "py_trees", "btcpp"):
        rec = TraceRecorder()
        result = task.episode(tree, seed, runtime=runtime, recorder=rec)
        traces.append((rec.frames, result))
    (fast, rf), (ref, rp), (engine, re) = traces
    assert rf == rp == re
    assert any(f.action == "get_fix" for f in fast)
    if text == "manual":
        assert rf.info["nav_fixes"] >= 2
    for i, (a, b, c) in enumerate(zip(fast, ref, engine, strict=True)):
        assert a == b == c, f"tick {i} differs"


def test_a_tree_with_fixes_runs_where_navigation_is_exact() -> None:
    """The navigation leaves are runnable in every marine world (task.runnable_leaves), so
    a tree learned under drift transfers to a world without: there fix_needed is false, and
    the drift-aware manual design scores exactly what the design without its fix subtree
    does, world by world. Learning still draws only from the scenario's groups."""
    from bt_search import api
    from bt_search.errors import GrammarError
    from bt_search.tree.model import parse

    with_fixes = (ROOT / "docs" / "trees" / "manual-drift.txt").read_text().strip()
    (row,) = api.transfer(with_fixes, ["marine-classic"], episodes=3)
    assert row.difference == 0.0 and row.difference_sem == 0.0
    classic = api.as_scenario("marine-classic")
    with pytest.raises(GrammarError, match="unknown condition 'fix_needed'"):
        classic.check_tree(parse(with_fixes))
    with pytest.raises(GrammarError, match="unknown action 'get_fixx'"):
        classic.check_tree(parse("? ( [get_fixx] [coverage] )"), run=True)
