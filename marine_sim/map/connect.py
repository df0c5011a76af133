"""Joining a roadmap's waypoints (:meth:`marine_sim.map.roadmap.Roadmap.build`): each to its
``k`` nearest, then the closest pairs across components until the graph is connected; in
free space (:func:`connect_free`) only by edges clear of the obstacles.

The nearest are found from squared distances, without square roots (:func:`k_nearest`): the
``k`` smallest squared distances are the ``k`` smallest distances unless two lie within
rounding of each other, which :data:`MARGIN` detects; then the distances decide, as they do
throughout :func:`k_nearest_stable` (the first ``k`` of each row's stable sort).
"""

from __future__ import annotations

import numpy as np

from bt_search.errors import ScenarioError
from marine_sim.map.obstacles import Obstacles

__all__ = ["connect", "connect_free", "distances", "k_nearest", "k_nearest_stable"]


def k_nearest_stable(d: np.ndarray, k: int) -> list[list[int]]:
    """Each row's ``k`` nearest columns, nearest first where it matters: the first ``k`` of
    the row's stable sort. A partial sort (``argpartition``) finds the same set unless the
    ``k``-th distance ties with the next one, when the stable sort decides (by index); the
    set is all :func:`connect` keeps, so the order within it is left as it falls."""
    if k >= d.shape[1]:
        return np.argsort(d, axis=1, kind="stable")[:, :k].tolist()
    part = np.argpartition(d, k - 1, axis=1)[:, :k]
    kth = np.take_along_axis(d, part, axis=1).max(axis=1)
    if ((d <= kth[:, None]).sum(axis=1) != k).any():  # a tie at the k-th: the stable order
        return np.argsort(d, axis=1, kind="stable")[:, :k].tolist()
    return part.tolist()


MARGIN = 1e-12
"""A relative gap between squared distances far wider than their rounding and the
distances' (a few units in the last place, 1e-16 each): across it the two orders agree."""


def k_nearest(xs: np.ndarray, ys: np.ndarray, k: int) -> list[list[int]]:
    """:func:`k_nearest_stable` of the points' distance matrix, found from their squared distances
    (no square roots): each row's ``k`` smallest squared distances are the ``k`` smallest
    distances when the next one is larger by :data:`MARGIN`, as it is but for a near tie;
    a near tie anywhere falls back to the distances themselves."""
    d2 = (xs[:, None] - xs[None, :]) ** 2 + (ys[:, None] - ys[None, :]) ** 2
    np.fill_diagonal(d2, np.inf)
    ranked = np.sort(d2, axis=1)  # k < n: column k is the (k+1)-th smallest
    kth = ranked[:, k - 1]
    if (ranked[:, k] > kth * (1.0 + MARGIN)).all():  # then exactly k lie at or below kth
        return (np.flatnonzero(d2 <= kth[:, None]) % len(xs)).reshape(-1, k).tolist()
    return k_nearest_stable(distances(xs, ys, xs, ys, True), k)


def distances(xa: np.ndarray, ya: np.ndarray, xb: np.ndarray, yb: np.ndarray,
               square: bool = False) -> np.ndarray:
    """The distances from each point ``a`` to each point ``b`` (``square``: ``a`` is ``b``,
    and each point's own distance is inf)."""
    d = np.hypot(xa[:, None] - xb[None, :], ya[:, None] - yb[None, :])
    if square:
        np.fill_diagonal(d, np.inf)
    return d


def connect(xs: np.ndarray, ys: np.ndarray, k: int) -> list[tuple[int, int]]:
    """k-nearest edges, then the closest cross-component pairs until connected."""
    n = len(xs)
    if n < 2:
        return []
    nearest = k_nearest(xs, ys, min(k, n - 1))
    keys: set[int] = set()  # edge (a, b), a < b, as a * n + b: the pairs' order
    for a in range(n):
        for b in nearest[a]:
            keys.add(a * n + b if a < b else b * n + a)
    parent = list(range(n))
    for key in keys:
        _join(parent, key // n, key % n)
    while True:
        r0 = _root(parent, 0)
        if all(_root(parent, i) == r0 for i in range(1, n)):
            break
        inside = np.array([_root(parent, i) == r0 for i in range(n)])
        sub = distances(xs[inside], ys[inside], xs[~inside], ys[~inside])
        i, j = np.unravel_index(int(np.argmin(sub)), sub.shape)
        a, b = int(np.flatnonzero(inside)[i]), int(np.flatnonzero(~inside)[j])
        keys.add(min(a, b) * n + max(a, b))
        _join(parent, a, b)
    return [(key // n, key % n) for key in sorted(keys)]


def _root(parent: list[int], a: int) -> int:
    """The root of ``a``'s set in the union-find forest ``parent`` (halving the path)."""
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


def _join(parent: list[int], a: int, b: int) -> None:
    """Join the sets of ``a`` and ``b``: ``a``'s root under ``b``'s."""
    parent[_root(parent, a)] = _root(parent, b)


def connect_free(xs: list[float], ys: list[float], ids: dict[str, int], k: int,
                  obstacles: Obstacles, clearance: tuple[float, float]
                  ) -> tuple[list[float], list[float], list[tuple[int, int]], dict[str, int]]:
    """:func:`connect` in free space: the sampled waypoints within ``clearance[0]`` of an
    obstacle are dropped; each waypoint is joined to its ``k`` nearest whose edge keeps
    ``clearance[1]`` from every obstacle; then, while the base's component is not
    everything, its closest clear pair to another component is joined; waypoints that no
    clear edge reaches are dropped. Raises ScenarioError when a special waypoint is among
    them."""
    special = set(ids.values())
    keep = [i for i in range(len(xs)) if i in special or obstacles.free(xs[i], ys[i],
                                                                         clearance[0])]
    renum = {old: new for new, old in enumerate(keep)}
    xs, ys = [xs[i] for i in keep], [ys[i] for i in keep]
    ids = {name: renum[i] for name, i in ids.items()}
    n = len(xs)
    xa, ya = np.array(xs), np.array(ys)
    d = distances(xa, ya, xa, ya, True)
    order = np.argsort(d, axis=1, kind="stable").tolist()
    c = clearance[1]

    def clear(a: int, b: int) -> bool:
        return obstacles.clear(xs[a], ys[a], xs[b], ys[b], c)

    edges: set[tuple[int, int]] = set()
    for a in range(n):
        joined = 0
        for b in order[a][:n - 1]:
            if joined >= k:
                break
            if clear(a, b):
                edges.add((min(a, b), max(a, b)))
                joined += 1
    root = ids.get("base", 0)
    while True:
        seen = _component(n, edges, root)
        if len(seen) == n:
            break
        inside = sorted(seen)
        outside = [i for i in range(n) if i not in seen]
        sub = d[np.ix_(inside, outside)]
        flat = np.argsort(sub, axis=None, kind="stable").tolist()
        joined = False
        for f in flat:
            a, b = inside[f // len(outside)], outside[f % len(outside)]
            if clear(a, b):
                edges.add((min(a, b), max(a, b)))
                joined = True
                break
        if not joined:  # the rest is walled off: drop it
            lost = [name for name, i in ids.items() if i not in seen]
            if lost:
                raise ScenarioError(f"task_params.obstacles: no clear path from base to "
                                    f"{', '.join(lost)} (the obstacles wall it off)")
            renum = {old: new for new, old in enumerate(inside)}
            xs, ys = [xs[i] for i in inside], [ys[i] for i in inside]
            edges = {(renum[a], renum[b]) for a, b in edges if a in renum and b in renum}
            ids = {name: renum[i] for name, i in ids.items()}
            break
    return xs, ys, sorted(edges), ids


def _component(n: int, edges: set[tuple[int, int]], root: int) -> set[int]:
    """The waypoints connected to ``root``."""
    adj: list[list[int]] = [[] for _ in range(n)]
    for a, b in edges:
        adj[a].append(b)
        adj[b].append(a)
    seen, stack = {root}, [root]
    while stack:
        for b in adj[stack.pop()]:
            if b not in seen:
                seen.add(b)
                stack.append(b)
    return seen
