"""The marine task's exploring actions: planners from waypoint to waypoint of the roadmap.

``coverage`` sweeps the roadmap's boustrophedon order (or straight lanes over the area,
``coverage.pattern: lanes``), ``shortest_path`` heads for the
nearest unvisited waypoint by path length, ``random_walk`` wanders to random neighbours (see
:mod:`marine_sim.behaviours`). They share the world's record of visited waypoints and start
afresh once every waypoint is visited.
"""

from __future__ import annotations

from typing import ClassVar, Final

from mypy_extensions import mypyc_attr

from bt_search.runtime.leaf import Status
from marine_sim.behaviours.actions import Action
from marine_sim.world import World

__all__ = ["Coverage", "Explore", "RandomWalk", "ShortestPath"]

RUNNING: Final = Status.RUNNING
_ARRIVE: Final = 2.0  # lane coverage: a point is reached within this many waypoint radii


@mypyc_attr(allow_interpreted_subclasses=True)
class Explore(Action):
    """A waypoint-to-waypoint planner over the roadmap (always RUNNING): it heads for
    :attr:`node` until it arrives there, then for the next one subclasses pick in
    :meth:`next_node`."""

    def __init__(self, world: World):
        super().__init__(world)
        self._node = -1

    @property
    def node(self) -> int:
        """The roadmap waypoint it heads for (-1: none yet)."""
        return self._node

    def next_node(self) -> int:
        """The waypoint to head for next."""
        raise NotImplementedError

    def _arrived(self) -> bool:
        return bool(self.world.visits.marked[self._node])

    def act(self, fresh: bool) -> Status:
        w = self.world
        w.vehicle.dive()
        new = fresh or self._node < 0 or self._arrived()
        if new:
            self._node = self.next_node()
        x, y = w.roadmap.point(self._node)
        self.travel(x, y, new)
        return RUNNING

    def reset(self) -> None:
        self._node = -1

    def _restart_if_done(self) -> None:
        w = self.world
        if w.visits.count >= w.roadmap.n:
            w.visits.reset()


@mypyc_attr(allow_interpreted_subclasses=True)
class Coverage(Explore):
    """The roadmap's sweep order, or (``coverage.pattern: lanes``) the world's
    :class:`~marine_sim.map.sweep.LaneSweep`: straight to its target point, with the point after
    it queued so that the pilot does not slow down; a point within twice the waypoint radius
    counts as reached (swept); among obstacles, along the roadmap when the straight leg is not
    clear (:meth:`~marine_sim.map.roadmap.Roadmap.route`). :attr:`node` is then the index of the
    lane point headed for."""

    name: ClassVar[str] = "coverage"

    def act(self, fresh: bool) -> Status:
        w = self.world
        sweep = w.lanes
        if sweep is None:
            return super().act(fresh)
        w.vehicle.dive()
        i = sweep.target()
        x, y = sweep.points[i]
        if w.distance_to(x, y) <= _ARRIVE * w.params.vehicle.waypoint_radius:
            sweep.sweep_point(i)
            i = sweep.target()
        if fresh or i != self._node or w.vehicle.owner is not self:
            legs = [sweep.points[i], sweep.points[sweep.after(i)]]
            if w.roadmap.obstacles is not None:  # around them when the leg is not clear
                legs[:1] = w.roadmap.route(w.x, w.y, *legs[0])
            w.vehicle.command(self, legs)
            self._node = i
        return RUNNING

    def next_node(self) -> int:
        w = self.world
        self._restart_if_done()
        order, visited = w.roadmap.coverage_order, w.visits.marked
        i = w.visits.sweep
        while i < len(order) and visited[order[i]]:
            i += 1
        if i >= len(order):  # the unvisited ones lie before the pointer
            i = 0
            while visited[order[i]]:
                i += 1
        w.visits.sweep = i
        return order[i]


@mypyc_attr(allow_interpreted_subclasses=True)
class ShortestPath(Explore):
    name: ClassVar[str] = "shortest_path"

    def next_node(self) -> int:
        w = self.world
        self._restart_if_done()
        rm = w.roadmap
        dist = rm.distances(rm.nearest(w.x, w.y))
        visited = w.visits.marked
        best, best_d = 0, float("inf")
        for i in range(rm.n):
            if not visited[i] and dist[i] < best_d:
                best, best_d = i, dist[i]
        return best


@mypyc_attr(allow_interpreted_subclasses=True)
class RandomWalk(Explore):
    name: ClassVar[str] = "random_walk"

    def __init__(self, world: World):
        super().__init__(world)
        self._prev = -1

    def _arrived(self) -> bool:
        w = self.world
        x, y = w.roadmap.point(self._node)
        return w.distance_to(x, y) <= w.params.roadmap.visit_radius

    def next_node(self) -> int:
        w = self.world
        rm = w.roadmap
        if self._node < 0:
            self._prev = -1
            return rm.nearest(w.x, w.y)
        options = [j for j in rm.neighbours(self._node) if j != self._prev]
        if not options:
            options = rm.neighbours(self._node) or [self._node]
        self._prev = self._node
        return options[min(len(options) - 1, int(w.walk.next() * len(options)))]

    def reset(self) -> None:
        self._node = -1
        self._prev = -1
