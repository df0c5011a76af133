"""A scenario as a family of worlds: ranged keys, drawn per world seed, the same in every
process; a file without ranges lays out every world alike, as before."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from bt_search.errors import ScenarioError
from bt_search.scenario.loader import load_scenario
from marine_sim.dynamics.streams import family_stream, streams
from marine_sim.map.entities import Placement
from marine_sim.map.layout import Layout
from marine_sim.params import parse_params
from marine_sim.params.family import Drawn
from marine_sim.task import make_task

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
FAMILY = {"comms": {"x": [60, 540], "y": [60, 540], "radius": [70, 120]},
          "base": {"x": [30, 570], "y": [30, 570]},
          "drop_off": {"x": [40, 560], "y": [40, 560]},
          "current": {"speed": [0.1, 0.6], "direction_deg": [0, 360],
                      "vortices": [{"x": [150, 450], "y": 300, "radius": [50, 100],
                                    "speed": [-0.3, 0.3]}]},
          "entities": {"targets": [3, 7], "mines": [3, 7], "objects": 5, "clutter": [4, 12]}}


def test_ranged_keys_are_listed_and_the_family_holds_their_middles() -> None:
    p = parse_params(FAMILY)
    paths = [d.path for d in p.family]
    assert ("comms", "x") in paths and ("current", "vortices", 0, "speed") in paths
    assert ("entities", "objects") not in paths and ("current", "vortices", 0, "y") not in paths
    assert p.comms.x == 300.0 and p.current.speed == pytest.approx(0.35)
    assert p.entities.targets == 5 and isinstance(p.entities.targets, int)
    assert Drawn(("entities", "clutter"), 4, 12, True) in p.family


def test_a_world_draws_every_ranged_key_inside_its_range() -> None:
    p = parse_params(FAMILY)
    seen = set()
    for seed in range(30):
        w = p.draw(family_stream(seed))
        assert w.family == ()
        assert 60 <= w.comms.x <= 540 and 70 <= w.comms.radius <= 120
        assert 0 <= w.current.direction_deg <= 360 and 0.1 <= w.current.speed <= 0.6
        assert -0.3 <= w.current.vortices[0].speed <= 0.3 and w.current.vortices[0].y == 300
        assert 3 <= w.entities.targets <= 7 and isinstance(w.entities.targets, int)
        assert w.entities.objects == 5
        seen.add(w.entities.mines)
    assert seen == {3, 4, 5, 6, 7}


def test_same_seed_same_world_and_different_seeds_differ() -> None:
    a, b = make_task(FAMILY), make_task(FAMILY)
    pa, la = a.plan(11)
    pb, lb = b.plan(11)
    assert pa == pb and la.placement == lb.placement and la.roadmap.xs == lb.roadmap.xs
    comms = {a.plan(s)[0].comms for s in range(10)}
    assert len(comms) == 10


def test_the_world_is_built_on_its_drawn_layout() -> None:
    task = make_task(FAMILY)
    params, layout = task.plan(4)
    world = task.world(4)
    assert world.params == params
    rm = layout.roadmap
    assert rm.point(rm.special["comms"]) == (params.comms.x, params.comms.y)
    assert rm.point(rm.special["base"]) == (params.base.x, params.base.y)
    assert math.dist(world.vehicle.position(), (params.base.x, params.base.y)) < 1e-9
    counts = [layout.placement.kinds.count(k) for k in range(4)]
    assert counts == list(params.entities.counts())


def test_without_ranges_nothing_is_drawn_and_worlds_are_as_before() -> None:
    task = make_task({})
    params, layout = task.plan(7)
    assert params is task.params and task.params.family == ()
    again = Layout.generate(task.params, streams(7)[0])
    assert layout.placement == again.placement and layout.heading == again.heading
    assert layout.roadmap.xs == again.roadmap.xs and layout.roadmap.edges == again.roadmap.edges


@pytest.mark.parametrize(("params", "message"), [
    ({"comms": {"x": [500, 100]}}, r"task_params.comms.x: expected a range \[lo, hi\] with lo"),
    ({"comms": {"x": [1, 2, 3]}}, r"task_params.comms.x: expected a number or a range"),
    ({"comms": {"x": [0, 700]}}, r"task_params.comms.x\[1\]: expected a number"),
    ({"entities": {"mines": [1.5, 3]}}, r"task_params.entities.mines\[0\]: expected an integer"),
    ({"current": {"speed": ["a", 1]}}, r"task_params.current.speed\[0\]"),
    ({"current": {"speed": [0.1, 2.2]}}, r"task_params.current.speed: the current reaches"),
])
def test_bad_ranges_name_the_key(params: dict[str, object], message: str) -> None:
    with pytest.raises(ScenarioError, match=message):
        parse_params(params)


def test_draws_use_the_family_stream_only() -> None:
    """The family stream is SeedSequence(seed)'s fourth child: the layout, sensor and walk
    streams are those of a world without ranges."""
    ss = np.random.SeedSequence(5).spawn(4)
    assert np.random.default_rng(ss[3]).random() == family_stream(5).random()
    assert np.random.default_rng(ss[0]).random() == streams(5)[0].random()


_CHILD = """
import json, sys
from marine_sim.task import make_task
task = make_task(json.loads(sys.argv[1]))
r = task.episode(task.manual_tree, 100004)
p = task.plan(100004)[0]
print(json.dumps([r.reward, r.info["distance"], p.comms.x, p.current.direction_deg]))
"""


def test_a_family_world_does_not_depend_on_the_process_hash_seed() -> None:
    outs = []
    for hash_seed in ("1", "4242"):
        env = {**os.environ, "PYTHONHASHSEED": hash_seed}
        done = subprocess.run([sys.executable, "-c", _CHILD, json.dumps(FAMILY)], env=env,
                              capture_output=True, text=True, check=True, timeout=120)
        outs.append(json.loads(done.stdout))
    assert outs[0] == outs[1]


def test_pictures_draw_the_world_of_their_seed() -> None:
    from marine_sim.render.record import record_episode

    task = make_task({**FAMILY, "duration_s": 40})
    rec = record_episode(task, task.manual_tree, 12, runtime="fast")
    assert rec.params == task.plan(12)[0] and rec.params.comms != task.params.comms


def _one_key_at_a_time(params: Any, family: tuple[Drawn, ...], rng: np.random.Generator) -> Any:
    """The reference for :func:`~marine_sim.params.family.draw`: each ranged key drawn and set
    by its own ``dataclasses.replace`` along its path, in family order."""
    def put(obj: Any, path: tuple[str | int, ...], value: Any) -> Any:
        head, rest = path[0], path[1:]
        if isinstance(obj, tuple):
            items = list(obj)
            items[int(head)] = put(items[int(head)], rest, value) if rest else value
            return tuple(items)
        return dataclasses.replace(obj, **{str(head): put(getattr(obj, str(head)), rest, value)
                                           if rest else value})

    out = params
    for d in family:
        value: Any = (int(rng.integers(int(d.lo), int(d.hi) + 1)) if d.integer
                      else float(rng.uniform(d.lo, d.hi)))
        path_value = out
        for key in d.path:
            path_value = (path_value[int(key)] if isinstance(path_value, tuple)
                          else getattr(path_value, str(key)))
        if d.integer and isinstance(path_value, float):
            value = float(value)
        out = put(out, d.path, value)
    return dataclasses.replace(out, family=())


def test_the_draw_sets_every_key_as_one_replace_per_key_would() -> None:
    """Each section is replaced once with all of its drawn keys (the grouped draw): the
    worlds are those of one key at a time, on this family and on every shipped one."""
    families = [parse_params(FAMILY)] + [
        load_scenario(path).task.params for path in sorted(SCENARIOS.glob("marine*.yaml"))]
    for p in families:
        for seed in range(40):
            assert p.draw(family_stream(seed)) == _one_key_at_a_time(p, p.family,
                                                                     family_stream(seed))


def _placed_by_arrays(params: Any, width: float, height: float,
                      rng: np.random.Generator) -> tuple[tuple[int, ...], tuple[float, ...],
                                                         tuple[float, ...]]:
    """The reference for :meth:`~marine_sim.map.entities.Placement.sample`, on arrays: each
    entity's first candidate whose least squared distance to those placed keeps the
    separation (the last when none does)."""
    counts = params.counts()
    kinds = [k for k, c in enumerate(counts) for _ in range(c)]
    n = len(kinds)
    m = min(params.margin, 0.45 * width, 0.45 * height)
    cand = rng.random((n, 30, 2)) * np.array([width - 2 * m, height - 2 * m]) + m
    pts = np.empty((n, 2))
    for i in range(n):
        c = cand[i]
        if i:
            d2 = ((c[:, None, :] - pts[None, :i, :]) ** 2).sum(axis=2).min(axis=1)
            ok = np.flatnonzero(d2 >= params.min_separation ** 2)
            c = c[ok[0] if len(ok) else 29]
        else:
            c = c[0]
        pts[i] = c
    order = rng.permutation(n)
    return (tuple(kinds[i] for i in order), tuple(float(pts[i, 0]) for i in order),
            tuple(float(pts[i, 1]) for i in order))


@pytest.mark.parametrize("separation", [0.0, 30.0, 120.0, 400.0])
def test_the_placement_is_the_array_rules(separation: float) -> None:
    """Crowded (400 m apart in 600 m: most entities take their last candidate), sparse and
    unconstrained placements alike."""
    p = parse_params({**FAMILY, "entities": {"targets": 6, "mines": 9, "objects": 5,
                                             "clutter": 10, "min_separation": separation}})
    for seed in range(25):
        placed = Placement.sample(p.entities, p.width, p.height, np.random.default_rng(seed))
        assert (placed.kinds, placed.xs, placed.ys) == _placed_by_arrays(
            p.entities, p.width, p.height, np.random.default_rng(seed))
