"""The lawnmower pattern of ``coverage: {pattern: lanes}``: straight lanes over the area.

:func:`lanes` lays east-west lanes over the rectangle ``[m, width - m] x [m, height - m]``
(``m`` the entities' margin): ``n = ceil((height - 2m) / swath)`` lanes, evenly spaced (at
most ``swath`` apart, the outer ones half a spacing in from the rectangle's edge), run
alternately left-to-right and right-to-left (boustrophedon), each cut into points at most
``swath / 2`` apart so that a sweep resumed after a pre-emption goes on from where it was.
The pattern starts at the lane end nearest ``start`` (the vehicle's base): bottom or top
lane, left or right end. Visiting the points in order sweeps the area once; the pattern
then runs backwards (:func:`cycle`), so a second sweep starts where the first ended.
"""

from __future__ import annotations

import math

__all__ = ["cycle", "lanes"]


def lanes(width: float, height: float, margin: float, swath: float,
          start: tuple[float, float]) -> list[tuple[float, float]]:
    """The sweep's points, in visiting order (see the module docstring)."""
    m = min(margin, 0.45 * width, 0.45 * height)
    x0, x1, y0, y1 = m, width - m, m, height - m
    n = max(1, math.ceil((y1 - y0) / swath - 1e-9))
    spacing = (y1 - y0) / n
    ys = [y0 + (k + 0.5) * spacing for k in range(n)]
    steps = max(1, math.ceil((x1 - x0) / (0.5 * swath) - 1e-9))
    xs = [x0 + (x1 - x0) * j / steps for j in range(steps + 1)]
    best: list[tuple[float, float]] = []
    best_d = math.inf
    for rows in (ys, ys[::-1]):
        for cols in (xs, xs[::-1]):
            d = math.hypot(cols[0] - start[0], rows[0] - start[1])
            if d < best_d - 1e-9:
                best_d = d
                best = [(x, y) for k, y in enumerate(rows)
                        for x in (cols if k % 2 == 0 else cols[::-1])]
    return best


def cycle(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The sweep there and back: ``points`` then the same points in reverse (without
    repeating the turning point), to be followed cyclically."""
    return points + points[-2:0:-1]
