"""Obstacles: the geometry, the roadmap and layout in free space, and the vehicle against
them (it never passes through one, a current holds it against one, contacts are counted)."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest
import yaml

from bt_search.errors import ScenarioError
from marine_sim.dynamics.body import CAT_VEHICLE, VEHICLE_RADIUS
from marine_sim.map.layout import EDGE_CLEARANCE, ENTITY_CLEARANCE, NODE_CLEARANCE
from marine_sim.map.obstacles import CAT_OBSTACLE, Obstacles
from marine_sim.params import Obstacle, parse_params
from marine_sim.task import make_task
from tests.marine_sim.marine_helpers import merge, place

ROOT = pathlib.Path(__file__).resolve().parents[2]
PIERS = {"boxes": [{"x": 150, "y": 80, "width": 12, "height": 140},
                   {"x": 420, "y": 300, "width": 120, "height": 10, "angle_deg": [20, 40]}],
         "discs": [{"x": [280, 320], "y": 330, "radius": [15, 30]}]}
STILL = {"current": {"speed": 0.0}, "sensor": {"max_range": 0}}
PENETRATION = 0.1
"""m: how far the vehicle's circle may overlap an obstacle (pymunk resolves contacts with
a slop of 0.02 m, and a contact is found one substep after it begins)."""


def _harbour() -> dict[str, object]:
    with open(ROOT / "scenarios" / "marine-harbour.yaml", encoding="utf-8") as f:
        return dict(yaml.safe_load(f)["task_params"])


def _brute_distance(o: Obstacles, x0: float, y0: float, x1: float, y1: float) -> float:
    return min(o.distance(x0 + t * (x1 - x0), y0 + t * (y1 - y0))
               for t in np.linspace(0.0, 1.0, 2001))


def test_segment_queries_agree_with_sampling_along_the_segment() -> None:
    o = Obstacles((Obstacle(50, 50, radius=10), Obstacle(100, 40, width=30, height=6,
                                                          angle_deg=35)))
    rng = np.random.default_rng(1)
    for _ in range(300):
        x0, y0, x1, y1 = (float(v) for v in rng.uniform(0, 150, 4))
        c = float(rng.uniform(0, 5))
        d = _brute_distance(o, x0, y0, x1, y1)
        if abs(d - c) > 0.05:  # away from the boundary (the sampling's resolution)
            assert o.clear(x0, y0, x1, y1, c) == (d > c), (x0, y0, x1, y1, c)
    assert o.distance(100, 40) < 0 and o.distance(50, 50) == -10
    assert not o.free(100 + 14 * math.cos(math.radians(35)),
                      40 + 14 * math.sin(math.radians(35)))


@pytest.mark.parametrize("seed", range(6))
def test_roadmap_lies_in_free_space_and_reaches_every_special_waypoint(seed: int) -> None:
    task = make_task(merge(_harbour(), {"obstacles": PIERS}))
    params, layout = task.plan(seed)
    rm, obs = layout.roadmap, layout.obstacles
    assert obs is not None and len(obs) == 3
    node_clear = NODE_CLEARANCE + params.vehicle.waypoint_radius
    for name, i in rm.special.items():
        assert obs.free(rm.xs[i], rm.ys[i], node_clear), name
    for i in range(rm.n):
        assert obs.free(rm.xs[i], rm.ys[i], min(node_clear, 0.0)), i
    for a, b in rm.edges:
        d = _brute_distance(obs, rm.xs[a], rm.ys[a], rm.xs[b], rm.ys[b])
        assert d > EDGE_CLEARANCE - 1e-6, (a, b, d)
    g = rm.graph
    import networkx as nx
    assert nx.is_connected(g)
    for x, y in zip(layout.placement.xs, layout.placement.ys, strict=True):
        assert obs.free(x, y, ENTITY_CLEARANCE - 1e-9)
    world = task.world(seed)
    assert world.lanes is not None
    assert all(obs.free(x, y, node_clear) for x, y in world.lanes.points)


def test_routes_among_obstacles_take_clear_legs() -> None:
    task = make_task(merge(_harbour(), {"obstacles": PIERS}))
    rm = task.layout(0).roadmap
    obs = rm.obstacles
    assert obs is not None
    route = rm.route(120.0, 60.0, 180.0, 60.0)  # across the first pier
    legs = list(zip([(120.0, 60.0), *route], route, strict=False))
    assert len(route) > 1
    for (x0, y0), (x1, y1) in legs:
        assert obs.clear(x0, y0, x1, y1), ((x0, y0), (x1, y1))


def _pier_world(params: dict[str, object]):  # type: ignore[no-untyped-def]
    world = make_task(merge(STILL, params)).world(0)
    place(world, 100.0, 300.0)
    return world


def _min_clearance(world, ticks: int) -> float:  # type: ignore[no-untyped-def]
    obs = world.layout.obstacles
    worst = math.inf
    spt = world.params.steps_per_tick
    for _ in range(ticks):
        world.sense()
        world.step_physics(spt)
        x, y = world.vehicle.position()
        worst = min(worst, obs.distance(x, y))
    return worst


@pytest.mark.parametrize("integrator", ["exact", "stepped", "reference"])
def test_the_true_track_never_penetrates_a_thin_pier(integrator: str) -> None:
    world = _pier_world({"integrator": integrator,
                         "obstacles": {"boxes": [{"x": 130, "y": 300, "width": 0.4,
                                                     "height": 80}]}})
    world.vehicle.command(world, [(200.0, 300.0)])  # straight through it, at full speed
    worst = _min_clearance(world, 60)
    assert worst >= VEHICLE_RADIUS - PENETRATION
    x, _ = world.vehicle.position()
    assert x < 130.0  # held on its side
    assert world.info()["collisions"] == 1  # one contact begun, however long it lasts


def test_a_current_pushing_into_an_obstacle_holds_the_vehicle_against_it() -> None:
    world = _pier_world({"current": {"speed": 1.2, "direction_deg": 0},
                         "obstacles": {"boxes": [{"x": 140, "y": 300, "width": 20,
                                                     "height": 200}]}})
    worst = _min_clearance(world, 200)  # no command: it drifts east with the water
    x, y = world.vehicle.position()
    assert worst >= VEHICLE_RADIUS - PENETRATION
    assert 130.0 - VEHICLE_RADIUS - PENETRATION <= x <= 130.0 - VEHICLE_RADIUS + 0.05
    assert abs(y - 300.0) < 1.0  # head-on and without friction: it stays put
    _, _, vx, _ = world.vehicle.state()
    assert abs(vx) < 0.05
    assert world.info()["collisions"] == 1


def test_a_glancing_pass_slides_along_and_gets_past() -> None:
    world = _pier_world({"obstacles": {"discs": [{"x": 150, "y": 300, "radius": 10}]}})
    world.vehicle.command(world, [(200.0, 302.0)])
    worst = _min_clearance(world, 120)
    assert worst >= VEHICLE_RADIUS - PENETRATION
    x, _ = world.vehicle.position()
    assert x > 190.0


def test_collision_penalty_and_end_of_episode() -> None:
    params = {"obstacles": {"boxes": [{"x": 130, "y": 300, "width": 2, "height": 80}]},
              "collision": {"penalty": 1.5, "end_episode": True}}
    world = _pier_world(params)
    world.vehicle.command(world, [(200.0, 300.0)])
    assert not world.finished
    _min_clearance(world, 40)
    assert world.info()["collisions"] == 1 and world.reward == -1.5
    assert world.finished


def test_without_obstacles_the_vehicle_collides_with_nothing() -> None:
    world = make_task({}).world(0)
    assert world.collider is None and world.layout.obstacles is None
    shape = world.vehicle.shape
    assert shape.sensor and shape.filter.mask == 0
    assert "collisions" not in world.info()
    solid = _pier_world({"obstacles": PIERS}).vehicle.shape
    assert not solid.sensor and solid.filter.categories == CAT_VEHICLE
    assert solid.filter.mask == CAT_OBSTACLE


def test_a_world_with_obstacles_copied_mid_episode_steps_on_like_the_original() -> None:
    world = _pier_world({"current": {"speed": 1.2, "direction_deg": 0},
                         "obstacles": {"boxes": [{"x": 140, "y": 300, "width": 20,
                                                     "height": 200}]}})
    _min_clearance(world, 50)
    twin = world.copy()
    for _ in range(60):
        for w in (world, twin):
            w.sense()
            w.step_physics(1)
        assert twin.vehicle.state() == world.vehicle.state()
    assert twin.info() == world.info()


def test_episodes_with_obstacles_are_reproducible_and_count_collisions() -> None:
    task = make_task(merge(_harbour(), {"obstacles": PIERS}))
    a = task.episode(task.manual_tree, 100001)
    b = make_task(merge(_harbour(), {"obstacles": PIERS})).episode(task.manual_tree, 100001)
    assert a == b
    assert "collisions" in a.info
    harbour = make_task(_harbour())
    # the runtime-equality tests (py_trees and fast: test_marine_determinism; BT.CPP:
    # test_btcpp_marine, seeds 100000-100009) run this seed: the drifting vehicle meets a pier
    assert harbour.episode(harbour.manual_tree, 100005).info["collisions"] >= 1


@pytest.mark.parametrize(("obstacles", "match"), [
    ({"boxes": [{"x": 1, "y": 2, "width": 3}]},
     r"^task_params\.obstacles\.boxes\[0\]\.height: missing"),
    ({"boxes": [{"x": 1, "y": 2, "radius": 3}]}, r"^task_params\.obstacles\.boxes\[0\]"),
    ({"discs": [{"x": 1, "radius": 3}]}, r"^task_params\.obstacles\.discs\[0\]\.y: missing"),
    ({"discs": [{"x": 1, "y": 2, "radius": 0}]},
     r"^task_params\.obstacles\.discs\[0\]\.radius: expected"),
    ({"discs": [{"x": 700, "y": 2, "radius": 1}]},
     r"^task_params\.obstacles\.discs\[0\]\.x: expected"),
    ({"discs": {"x": 1}}, r"^task_params\.obstacles\.discs: expected a list"),
    ({"shoals": []}, r"^task_params\.obstacles"),
    ([{"x": 1}], r"^task_params\.obstacles: expected a mapping"),
])
def test_bad_obstacles_are_refused_naming_the_key(obstacles: object, match: str) -> None:
    with pytest.raises(ScenarioError, match=match):
        parse_params({"obstacles": obstacles})


def test_a_zone_inside_an_obstacle_is_refused_naming_it() -> None:
    with pytest.raises(ScenarioError, match=r"^task_params\.base: "):
        make_task({"obstacles": {"discs": [{"x": 300, "y": 30, "radius": 5}]}})  # the default base
    task = make_task({"obstacles": {"discs": [{"x": [100, 300], "y": 30, "radius": 5}]}})
    with pytest.raises(ScenarioError, match=r"^task_params\.base: "):  # a world's draw
        for seed in range(200):
            task.layout(seed)
    with pytest.raises(ScenarioError, match=r"^task_params\.collision\.penalty"):
        parse_params({"collision": {"penalty": -1}})
