"""The lawnmower pattern of ``coverage: {pattern: lanes}``: straight lanes over the area.

:func:`lanes` lays east-west lanes over the rectangle ``[m, width - m] x [m, height - m]``
(``m`` the entities' margin): ``n = ceil((height - 2m) / swath)`` lanes, evenly spaced (at
most ``swath`` apart, the outer ones half a spacing in from the rectangle's edge), run
alternately left-to-right and right-to-left (boustrophedon), each cut into points at most
``swath / 2`` apart. The pattern starts at the lane end nearest ``start`` (the vehicle's
base): bottom or top lane, left or right end.

:class:`LaneSweep` is one episode's progress over the pattern: a point is *swept* once the
vehicle has been within ``swath / 2`` of it submerged (the sonar has looked at it from
within ``r0`` with the default swath), or has reached it; the sweep heads for the first
unswept point at or after its pointer in the pattern's order (then the ones skipped before
it), so what was swept in passing (on the way to a contact, say) is not swept again. Once
every point is swept, all are unswept again and the order reverses: the next sweep starts
where the last one ended. With obstacles, the points inside one (or too close to it) are
left out of the pattern.
"""

from __future__ import annotations

import functools
import math
from typing import TYPE_CHECKING

from mypy_extensions import mypyc_attr

if TYPE_CHECKING:
    from marine_sim.map.obstacles import Obstacles

__all__ = ["LanePattern", "LaneSweep", "lane_pattern", "lanes", "mark_within"]

_SLACK = 1e-6  # m: a mark skips its tests only when this much short of the nearest point


def lanes(width: float, height: float, margin: float, swath: float,
          start: tuple[float, float], obstacles: Obstacles | None = None,
          clearance: float = 0.0) -> list[tuple[float, float]]:
    """The sweep's points, in visiting order (see the module docstring); with
    ``obstacles``, less the points within ``clearance`` of one."""
    m = min(margin, 0.45 * width, 0.45 * height)
    x0, x1, y0, y1 = m, width - m, m, height - m
    n = max(1, math.ceil((y1 - y0) / swath - 1e-9))
    spacing = (y1 - y0) / n
    ys = [y0 + (k + 0.5) * spacing for k in range(n)]
    steps = max(1, math.ceil((x1 - x0) / (0.5 * swath) - 1e-9))
    xs = [x0 + (x1 - x0) * j / steps for j in range(steps + 1)]
    corner: tuple[list[float], list[float]] | None = None  # (rows, cols) nearest the start
    best_d = math.inf
    for rows in (ys, ys[::-1]):
        for cols in (xs, xs[::-1]):
            d = math.hypot(cols[0] - start[0], rows[0] - start[1])
            if d < best_d - 1e-9:
                best_d = d
                corner = (rows, cols)
    best: list[tuple[float, float]] = []
    if corner is not None:
        rows, cols = corner
        back = cols[::-1]
        best = [(x, y) for k, y in enumerate(rows) for x in (cols if k % 2 == 0 else back)]
    if obstacles is not None:
        best = [(x, y) for x, y in best if obstacles.free(x, y, clearance)]
    return best


def mark_within(candidates: list[int], xs: tuple[float, ...] | list[float],
                ys: tuple[float, ...] | list[float], x: float, y: float, radius: float,
                r2: float, marks: bytearray) -> tuple[list[int], int, float]:
    """Mark (``marks[i] = 1``) every unmarked candidate ``i`` within ``radius`` of ``(x, y)``
    (``r2`` its square, as the caller computes it). Returns the candidates still unmarked,
    how many were marked, and the square of how far the vehicle may move from ``(x, y)``
    before the nearest of those left could come within ``radius`` (less :data:`_SLACK`; -1
    when that is no distance): the lane sweep's and the roadmap visits' rule."""
    left = []
    marked = 0
    nearest = math.inf
    for i in candidates:
        if not marks[i]:
            d2 = (xs[i] - x) ** 2 + (ys[i] - y) ** 2
            if d2 <= r2:
                marks[i] = 1
                marked += 1
            else:
                left.append(i)
                if d2 < nearest:
                    nearest = d2
    clear = math.sqrt(nearest) - radius - _SLACK
    return left, marked, clear * clear if clear > 0.0 else -1.0


@mypyc_attr(allow_interpreted_subclasses=True)
class LanePattern:
    """A lane pattern's points and, per grid cell of ``swath / 2``, the points that can lie
    within ``swath / 2`` of a spot in it (the 3x3 block of cells around it, built on first
    use). Immutable but for that memo, so the episodes of a world share one
    (:func:`lane_pattern`)."""

    def __init__(self, points: list[tuple[float, float]], swath: float):
        self.points = tuple(points)
        self.xs = tuple(x for x, _ in points)
        self.ys = tuple(y for _, y in points)
        self.n = len(points)
        r = 0.5 * swath
        self.radius = r
        self.r2 = r * r
        self.cell = r
        grid: dict[tuple[int, int], list[int]] = {}
        for i, (x, y) in enumerate(points):
            grid.setdefault((int(x // r), int(y // r)), []).append(i)
        self._grid = grid
        self._around: dict[tuple[int, int], tuple[int, ...]] = {}

    def around(self, cx: int, cy: int) -> tuple[int, ...]:
        """The points in the 3x3 cells around cell ``(cx, cy)``, column by column."""
        near = self._around.get((cx, cy))
        if near is None:
            grid = self._grid
            near = self._around[cx, cy] = tuple(
                i for gx in (cx - 1, cx, cx + 1) for gy in (cy - 1, cy, cy + 1)
                for i in grid.get((gx, gy), ()))
        return near


@functools.lru_cache(maxsize=256)
def lane_pattern(width: float, height: float, margin: float, swath: float,
                 start: tuple[float, float], obstacles: Obstacles | None = None,
                 clearance: float = 0.0) -> LanePattern:
    """The :class:`LanePattern` of :func:`lanes` (one per argument set: they are immutable;
    a world's obstacles are one object shared by its episodes)."""
    return LanePattern(lanes(width, height, margin, swath, start, obstacles, clearance), swath)


@mypyc_attr(allow_interpreted_subclasses=True)
class LaneSweep:
    """One episode's progress over a lane pattern (see the module docstring)."""

    def __init__(self, pattern: LanePattern):
        self.pattern = pattern
        self.points = pattern.points
        self.n = pattern.n
        self.order = list(range(self.n))
        self.swept = bytearray(self.n)
        self.n_swept = 0
        self.pointer = 0
        self.sweeps = 0  # completed sweeps
        self._cx = self._cy = math.nan  # the grid cell of the last mark
        self._near: list[int] = []  # the points around that cell not yet swept
        self._x0 = self._y0 = 0.0  # where the last test of them was made ...
        self._clear2 = -1.0  # ... and the square of how far the vehicle may move from there

    def mark(self, x: float, y: float) -> None:
        """The vehicle is at ``(x, y)``, submerged: points within ``swath / 2`` are swept.

        The points that can be within ``swath / 2`` are those around the vehicle's grid cell
        (rebuilt when it changes cell). Each mark that tests them also notes how far the
        vehicle may move before the nearest of those left could come within reach (less a
        micrometre, far above rounding); a mark from within that distance, in the same
        cell, has nothing to sweep and tests nothing.
        """
        cell = self.pattern.cell
        cx, cy = x // cell, y // cell  # whole numbers, as floats
        swept = self.swept
        if cx != self._cx or cy != self._cy:
            self._cx, self._cy = cx, cy
            self._near = [i for i in self.pattern.around(int(cx), int(cy)) if not swept[i]]
        else:
            dx, dy = x - self._x0, y - self._y0
            if dx * dx + dy * dy < self._clear2:
                return
        near = self._near
        if not near:
            self._clear2 = math.inf
            self._x0, self._y0 = x, y
            return
        pattern = self.pattern
        self._near, marked, self._clear2 = mark_within(near, pattern.xs, pattern.ys, x, y,
                                                       pattern.radius, pattern.r2, swept)
        self.n_swept += marked
        self._x0, self._y0 = x, y

    def sweep_point(self, i: int) -> None:
        """Point ``i`` is swept."""
        if not self.swept[i]:
            self.swept[i] = 1
            self.n_swept += 1

    def target(self) -> int:
        """The point to head for: the first unswept one from the pointer on (restarting the
        pattern, reversed, once every point is swept)."""
        if self.n_swept >= self.n:
            self.swept[:] = bytes(self.n)
            self.n_swept = 0
            self._cx = math.nan
            self.order.reverse()
            self.pointer = 0
            self.sweeps += 1
        order, swept = self.order, self.swept
        k = self.pointer
        while k < self.n and swept[order[k]]:
            k += 1
        if k >= self.n:  # the unswept ones lie before the pointer
            k = 0
            while swept[order[k]]:
                k += 1
        self.pointer = k
        return order[k]

    def after(self, i: int) -> int:
        """The point that follows point ``i`` in the current order (the pilot's next)."""
        k = self.order.index(i) if self.order[self.pointer] != i else self.pointer
        return self.order[min(k + 1, self.n - 1)]
