"""The roadmap waypoints one episode has visited, and the coverage sweep's place among them.

A waypoint is visited when the vehicle (where it believes it is) comes within the roadmap's
``visit_radius`` of it. :meth:`Visits.update` runs every tick, so it tests little: it keeps
the roadmap cell the vehicle is in (:meth:`~marine_sim.map.roadmap.Roadmap.cell`), a box
inside it, the cell's unvisited waypoints, and how far the vehicle may move from where they
were last tested before the nearest of them could come within the radius
(:func:`~marine_sim.map.sweep.mark_within`); it tests nothing while the vehicle stays that
close, in the cell. The exploration planners (:mod:`marine_sim.behaviours.explore`) read
:attr:`Visits.marked` and :attr:`Visits.count`, and keep the coverage sweep's position in
:attr:`Visits.sweep`.
"""

from __future__ import annotations

import math

from mypy_extensions import mypyc_attr

from marine_sim.map.roadmap import Roadmap
from marine_sim.map.sweep import mark_within

_NO_BOX = (math.inf, math.inf, -math.inf, -math.inf)  # holds no point


@mypyc_attr(allow_interpreted_subclasses=True)
class Visits:
    """Which waypoints of ``roadmap`` the vehicle has visited in one episode."""

    def __init__(self, roadmap: Roadmap) -> None:
        self.roadmap = roadmap
        self.marked = bytearray(roadmap.n)
        """``marked[i]`` is 1 once waypoint ``i`` is visited."""
        self.count = 0
        """How many waypoints are marked."""
        self.sweep = 0
        """coverage: the position in the roadmap's sweep order."""
        self._cell = -1  # the roadmap cell of the vehicle, ...
        self._box = _NO_BOX  # ... a box inside it, ...
        self._candidates: list[int] = []  # ... its unvisited waypoints, ...
        self._x = 0.0  # ... where they were last tested ...
        self._y = 0.0
        self._clear2 = -1.0  # ... and how far (squared) the vehicle may go from there

    def update(self, x: float, y: float) -> None:
        """Mark the waypoints within the visit radius of the vehicle at ``(x, y)``."""
        x0, y0, x1, y1 = self._box
        if not (x0 < x < x1 and y0 < y < y1):
            cell = self.roadmap.cell(x, y)
            if cell != self._cell:
                self._cell = cell
                self._box = self.roadmap.cell_box(cell)
                marked = self.marked
                self._candidates = [i for i in self.roadmap.bucket(cell) if not marked[i]]
                self._clear2 = -1.0
        if self._candidates:
            dx, dy = x - self._x, y - self._y
            if dx * dx + dy * dy >= self._clear2:
                self._mark(x, y)

    def _mark(self, x: float, y: float) -> None:
        """Mark the candidate waypoints of the vehicle's cell within the visit radius; note
        how far the vehicle may move before the nearest one left could come within it (less
        a micrometre): :meth:`update` tests nothing while it stays that close, in the cell
        (inside the cell's :meth:`~marine_sim.map.roadmap.Roadmap.cell_box`, or found in it)."""
        rm = self.roadmap
        self._candidates, marked, self._clear2 = mark_within(
            self._candidates, rm.xs, rm.ys, x, y, rm.visit_radius, rm.visit_radius ** 2,
            self.marked)
        self.count += marked
        self._x = x
        self._y = y

    def reset(self) -> None:
        """Forget every visit (the planners start a new sweep)."""
        self.marked[:] = bytes(self.roadmap.n)
        self.count = 0
        self.sweep = 0
        self._cell = -1
        self._box = _NO_BOX
