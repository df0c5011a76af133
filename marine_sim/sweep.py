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

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from marine_sim.obstacles import Obstacles

__all__ = ["LaneSweep", "lanes"]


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
    best: list[tuple[float, float]] = []
    best_d = math.inf
    for rows in (ys, ys[::-1]):
        for cols in (xs, xs[::-1]):
            d = math.hypot(cols[0] - start[0], rows[0] - start[1])
            if d < best_d - 1e-9:
                best_d = d
                best = [(x, y) for k, y in enumerate(rows)
                        for x in (cols if k % 2 == 0 else cols[::-1])]
    if obstacles is not None:
        best = [(x, y) for x, y in best if obstacles.free(x, y, clearance)]
    return best


class LaneSweep:
    """One episode's progress over a lane pattern (see the module docstring)."""

    def __init__(self, points: list[tuple[float, float]], swath: float):
        self.points = points
        self.n = len(points)
        self.order = list(range(self.n))
        self.swept = bytearray(self.n)
        self.n_swept = 0
        self.pointer = 0
        self.sweeps = 0  # completed sweeps
        r = 0.5 * swath
        self._r2 = r * r
        self._cell = r
        grid: dict[tuple[int, int], list[int]] = {}
        for i, (x, y) in enumerate(points):
            grid.setdefault((int(x // r), int(y // r)), []).append(i)
        self._grid = grid
        self._at: tuple[int, int] | None = None  # the grid cell of the last mark
        self._near: list[int] = []  # the points near that cell not yet swept

    def mark(self, x: float, y: float) -> None:
        """The vehicle is at ``(x, y)``, submerged: points within ``swath / 2`` are swept."""
        cell = (int(x // self._cell), int(y // self._cell))
        if cell != self._at:
            self._at = cell
            cx, cy = cell
            grid = self._grid
            self._near = [i for gx in (cx - 1, cx, cx + 1) for gy in (cy - 1, cy, cy + 1)
                          for i in grid.get((gx, gy), ())]
        near = self._near
        if not near:
            return
        pts, swept, r2 = self.points, self.swept, self._r2
        left = []
        for i in near:
            if not swept[i]:
                px, py = pts[i]
                if (px - x) ** 2 + (py - y) ** 2 <= r2:
                    self.sweep_point(i)
                else:
                    left.append(i)
        self._near = left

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
            self._at = None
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
