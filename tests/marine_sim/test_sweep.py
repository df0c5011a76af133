"""The lane pattern: lanes at most a swath apart inside the area, starting at the corner
nearest the base; a sweep that is done starts again backwards; the fire log's counts."""

from __future__ import annotations

import itertools
import math

import pytest
from marine_helpers import QUIET, believe, make_world

from marine_sim.map.sweep import LanePattern, LaneSweep, lanes
from marine_sim.params import parse_params


@pytest.mark.parametrize("start", [(300, 30), (590, 590), (10, 580), (580, 10)])
def test_lanes_cover_the_area_from_the_corner_nearest_the_start(start: tuple[float, float]) -> None:
    pts = lanes(600, 600, 30, 80, start)
    assert all(30 <= x <= 570 and 30 <= y <= 570 for x, y in pts)
    ys = sorted({y for _, y in pts})
    assert len(ys) == math.ceil(540 / 80)
    assert ys[0] - 30 == pytest.approx(570 - ys[-1])
    gaps = [b - a for a, b in itertools.pairwise(ys)]
    assert max(gaps) <= 80 and min(gaps) == pytest.approx(max(gaps))
    corners = [(x, y) for x in (30, 570) for y in (ys[0], ys[-1])]
    assert pts[0] == min(corners, key=lambda c: math.dist(c, start))
    steps = [math.dist(a, b) for a, b in itertools.pairwise(pts)]
    assert max(steps) <= 80 + 1e-9  # along a lane <= swath / 2, between lanes the spacing


def test_a_finished_sweep_starts_again_backwards() -> None:
    sweep = LaneSweep(LanePattern(lanes(600, 600, 30, 80, (0, 0)), 80))
    last = sweep.order[-1]
    for i in range(sweep.n):
        sweep.sweep_point(i)
    assert sweep.target() == last and sweep.sweeps == 1 and sweep.n_swept == 0


def test_the_default_swath_follows_the_sonar() -> None:
    assert parse_params({"coverage": {"pattern": "lanes"}}).coverage.swath == 80.0
    p = parse_params({"coverage": {"pattern": "lanes"}, "sensor": {"r0": 50, "max_range": 40}})
    assert p.coverage.swath == 80.0
    assert parse_params({"coverage": {"pattern": "lanes", "swath": 100}}).coverage.swath == 100


def test_fire_log_counts_each_contact_once_and_checks_it_against_the_truth() -> None:
    world = make_world(QUIET, [("target", 100, 100), ("clutter", 200, 200)])
    log = world.track()
    believe(world, "target", 102, 100)
    believe(world, "target", 200, 203)  # really clutter
    from marine_sim.behaviours import CONDITIONS
    cond = CONDITIONS["target_found"](world)
    for _ in range(3):
        cond.tick()
    assert log.counts()["target_found"] == (2, 1, 1)
    believe(world, "mine", 100, 100, p=0.6)  # likely: a target lies there
    CONDITIONS["likely_target_found"](world).tick()
    assert log.counts()["likely_target_found"] == (1, 1, 1)
    assert log.counts()["mine_found"] == (0, 0, 0)


def test_fire_log_judges_real_where_the_detections_came_from_and_located_where_believed() -> None:
    world = make_world(QUIET, [("target", 100, 100), ("target", 300, 300)])
    log = world.track()
    drifted = believe(world, "target", 114, 100)  # recorded 14 m east of the truth ...
    drifted.sx = 14.0  # ... because the estimate was 14 m east when it was seen
    wrong = believe(world, "target", 300, 300)  # at a target, but seen from 20 m off:
    wrong.sx, wrong.sy = 20.0, 0.0  # its detections came from (280, 300), where nothing is
    from marine_sim.behaviours import CONDITIONS
    CONDITIONS["target_found"](world).tick()
    assert log.counts()["target_found"] == (2, 1, 1)  # real: drifted; located: wrong
