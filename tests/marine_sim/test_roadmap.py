"""The roadmap: seeded, connected, with planners' queries that agree with networkx."""

from __future__ import annotations

import itertools
import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from marine_sim.map.roadmap import Roadmap
from marine_sim.params import RoadmapParams

SPECIAL = {"base": (300.0, 30.0), "comms": (60.0, 540.0), "drop_off": (540.0, 60.0)}


def _build(seed: int = 0, **kw: int) -> Roadmap:
    return Roadmap.build(RoadmapParams(**kw), 600, 600, SPECIAL, np.random.default_rng(seed))


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("k", [1, 2, 6])
def test_roadmap_is_connected_and_holds_the_special_waypoints(seed: int, k: int) -> None:
    rm = _build(seed, k_nearest=k)
    g = rm.graph
    assert nx.is_connected(g)
    assert g.number_of_nodes() == 100 + 3
    for name, (x, y) in SPECIAL.items():
        assert rm.point(rm.special[name]) == (x, y)
    assert all(0 <= x <= 600 and 0 <= y <= 600 for x, y in zip(rm.xs, rm.ys, strict=True))


def test_roadmap_is_seeded() -> None:
    assert _build(3).xs == _build(3).xs
    assert _build(3).xs != _build(4).xs


def test_shortest_paths_match_networkx() -> None:
    rm = _build(1)
    g = rm.graph
    for source in (0, 17, rm.special["comms"]):
        lengths = nx.single_source_dijkstra_path_length(g, source)
        dist = rm.distances(source)
        for node, length in lengths.items():
            assert dist[node] == pytest.approx(length)
        path = rm.path(source, rm.special["drop_off"])
        assert path[0] == source and path[-1] == rm.special["drop_off"]
        assert sum(g[a][b]["weight"] for a, b in itertools.pairwise(path)) == \
            pytest.approx(dist[rm.special["drop_off"]])


def test_nearest_and_near() -> None:
    rm = _build(2)
    for x, y in ((0.0, 0.0), (300.0, 300.0), (599.0, 10.0)):
        best = min(range(rm.n), key=lambda i: math.hypot(rm.xs[i] - x, rm.ys[i] - y))
        assert rm.nearest(x, y) == best
        near = rm.near(x, y)
        truth = [i for i in range(rm.n)
                 if math.hypot(rm.xs[i] - x, rm.ys[i] - y) <= rm.visit_radius]
        assert sorted(near) == truth


def test_nearest_is_numpys_argmin_ties_included() -> None:
    """The compiled nearest is the argmin of numpy's squared distances (the lowest index on
    a tie), bit for bit, also at points equidistant from two waypoints."""
    rm = _build(3)
    rng = np.random.default_rng(0)
    points = [tuple(p) for p in rng.uniform(-50, 650, size=(500, 2))]
    points += [((rm.xs[i] + rm.xs[i + 1]) / 2, (rm.ys[i] + rm.ys[i + 1]) / 2)
               for i in range(rm.n - 1)]  # midpoints: ties wherever the halves round alike
    points += [(rm.xs[i], rm.ys[i]) for i in range(rm.n)]
    xa, ya = np.array(rm.xs), np.array(rm.ys)
    for x, y in points:
        assert rm.nearest(x, y) == int(np.argmin((xa - x) ** 2 + (ya - y) ** 2))


def test_coverage_order_is_a_boustrophedon_over_every_waypoint() -> None:
    rm = _build(0)
    order = rm.coverage_order
    assert sorted(order) == list(range(rm.n))
    ys = [rm.ys[i] for i in order]
    assert ys[0] < 150 and ys[-1] > 450  # bottom to top


def test_route_ends_at_the_goal_and_follows_the_roadmap() -> None:
    rm = _build(0)
    route = rm.route(300.0, 30.0, 61.0, 539.0)
    assert route[-1] == (61.0, 539.0)
    assert len(route) > 3
    points = set(zip(rm.xs, rm.ys, strict=True))
    assert all(p in points for p in route[:-1])
    assert rm.route(300.0, 30.0, 301.0, 31.0) == [(301.0, 31.0)]


def test_the_partial_sort_finds_the_stable_sorts_nearest_sets_ties_included() -> None:
    """``k_nearest_stable`` (argpartition) against the first k of the stable sort, as sets: on
    random points, and on a grid where every k-th distance ties."""
    import numpy as np

    from marine_sim.map.connect import k_nearest_stable

    rng = np.random.default_rng(0)
    grid = np.array([(float(i % 5), float(i // 5)) for i in range(25)])
    for pts in [rng.random((60, 2)) * 600 for _ in range(20)] + [grid]:
        d = np.hypot(pts[:, None, 0] - pts[None, :, 0], pts[:, None, 1] - pts[None, :, 1])
        np.fill_diagonal(d, np.inf)
        for k in (1, 2, 3, 4, 6, len(pts) - 1):
            stable = np.argsort(d, axis=1, kind="stable")[:, :k].tolist()
            assert [set(r) for r in k_nearest_stable(d, k)] == [set(r) for r in stable], k


def _hypot_neighbours(xs: np.ndarray, ys: np.ndarray, k: int) -> list[set[int]]:
    """The reference: each row's k nearest by the distances themselves (``np.hypot``), first
    k of the stable sort."""
    d = np.hypot(xs[:, None] - xs[None, :], ys[:, None] - ys[None, :])
    np.fill_diagonal(d, np.inf)
    return [set(r) for r in np.argsort(d, axis=1, kind="stable")[:, :k].tolist()]


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 40), st.integers(1, 8),
       st.sampled_from(["random", "grid", "duplicates", "near ties"]))
def test_the_squared_distances_find_the_distances_nearest_sets(seed: int, n: int, k: int,
                                                               kind: str) -> None:
    """``k_nearest`` (no square roots, a margin for rounding, the distances on a near
    tie) gives the sets the distances' stable sort gives: on random points, on a grid where
    the k-th distance ties, with points repeated, and with distances a rounding apart."""
    from marine_sim.map.connect import k_nearest

    rng = np.random.default_rng(seed)
    pts = rng.random((n, 2)) * 600
    if kind == "grid":
        pts = np.array([(float(i % 5) * 10, float(i // 5) * 10) for i in range(n)])
    elif kind == "duplicates":
        pts[n // 2:] = pts[:n - n // 2]
    elif kind == "near ties":  # the others on a circle around point 0, a rounding apart
        angle = rng.random(n - 1) * 2 * np.pi
        r = 100.0 * (1.0 + rng.integers(0, 3, n - 1) * 1e-15)
        pts[1:] = pts[0] + np.column_stack([r * np.cos(angle), r * np.sin(angle)])
    k = min(k, n - 1)
    xs, ys = pts[:, 0].copy(), pts[:, 1].copy()
    assert [set(r) for r in k_nearest(xs, ys, k)] == _hypot_neighbours(xs, ys, k)


@pytest.mark.parametrize("seed", range(40))
def test_the_edges_are_those_of_the_distance_matrix(seed: int) -> None:
    """``connect`` against the rule it implements, spelled out on the full distance matrix:
    the k-nearest edges, then the closest pair across components until one is left."""
    from marine_sim.map.connect import connect

    rng = np.random.default_rng(seed)
    n, k = int(rng.integers(2, 60)), int(rng.integers(1, 4))
    # clusters far apart: the k nearest leave components to join
    pts = rng.random((n, 2)) * 50 + rng.integers(0, 4, (n, 1)) * 1000.0
    xs, ys = pts[:, 0].copy(), pts[:, 1].copy()
    d = np.hypot(xs[:, None] - xs[None, :], ys[:, None] - ys[None, :])
    np.fill_diagonal(d, np.inf)
    g = nx.Graph()
    g.add_nodes_from(range(n))
    for a, near in enumerate(_hypot_neighbours(xs, ys, min(k, n - 1))):
        g.add_edges_from((a, b) for b in near)
    while not nx.is_connected(g):
        inside = sorted(nx.node_connected_component(g, 0))
        outside = [i for i in range(n) if i not in set(inside)]
        sub = d[np.ix_(inside, outside)]
        i, j = np.unravel_index(int(np.argmin(sub)), sub.shape)
        g.add_edge(inside[i], outside[j])
    assert connect(xs, ys, k) == sorted((min(e), max(e)) for e in g.edges)
