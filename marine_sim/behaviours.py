"""The leaf logic of the marine task: 9 actions, 8 conditions, and the factory binding them.

Every leaf implements :class:`bt_search.runtime.leaf.Leaf` and is shared by both runtimes. An action
is *fresh* unless its previous tick returned RUNNING and no ``halt()`` came since; a fresh
action (re)plans. While RUNNING an action owns the vehicle's pilot; on SUCCESS, FAILURE or
``halt()`` it drops its plan and releases the pilot (the vehicle stops thrusting and drifts)
unless another action has taken it over in the meantime. Depth: the search and work actions
dive (the sonar only works submerged); ``report`` surfaces; ``go_to_comms`` keeps the depth.

Conditions (SUCCESS/FAILURE only, no side effects). "Believed" means a posterior of at least
``belief.found``; "likely" at least ``belief.likely``:

- ``in_comms``: the vehicle is inside the comms circle.
- ``at_surface``: the vehicle is fully surfaced.
- ``target_found``: a believed target not yet reported.
- ``mine_found``: a believed mine not yet disarmed.
- ``is_armed``: the nearest believed mine is still armed. Every real mine is armed until it
  is disarmed, and the vehicle cannot tell an inert one from afar, so this holds exactly when
  a believed, not yet disarmed mine exists (``! (is_armed)`` guards the transient tick
  after a disarm).
- ``object_found``: a believed object not yet picked up.
- ``carrying_object``: an object is on board.
- ``likely_target_found``: a contact not yet inspected whose P(target, mine or object) is at
  least ``likely`` but which is not yet believed to be any of them.

Actions (RUNNING while working, SUCCESS when done, FAILURE when not applicable):

- ``go_to_comms``: roadmap route to the comms centre; SUCCESS within 0.7 radius of it.
- ``report``: FAILURE with nothing to report or outside comms; else surfaces (steering to the
  comms centre), transmits for ``report_s`` at the surface, reports every believed target
  (rewarded per real one), SUCCESS.
- ``disarm``: FAILURE with no believed mine; else goes to the nearest one, holds within
  ``work_radius`` submerged for ``disarm_s`` and disarms: SUCCESS if a real mine was there,
  FAILURE if not (the contact is set aside either way). It retargets if its contact stops
  being believed a mine on the way.
- ``pick_up``: the same for objects with ``pick_up_s``; FAILURE also when already carrying.
- ``take_to_drop_off``: FAILURE when not carrying; else goes to the drop-off, holds there for
  ``drop_off_s`` and delivers: SUCCESS.
- ``go_to_likely_target``: FAILURE with no likely contact; else goes to the nearest one and
  marks it inspected once within ``inspect_range`` (where the sonar sees it well): SUCCESS;
  also SUCCESS when the contact resolves (found or dismissed) on the way.
- ``random_walk``: from the nearest waypoint, to a random roadmap neighbour (not straight
  back unless at a dead end), and on; always RUNNING.
- ``shortest_path``: greedy exploration: the shortest roadmap path to the nearest unvisited
  waypoint (by path length), then the next; always RUNNING.
- ``coverage``: a systematic lawnmower: the next unvisited waypoint in the roadmap's
  boustrophedon order, reached along the roadmap; always RUNNING.

The three planners share the world's record of visited waypoints (any waypoint the vehicle
passes within ``roadmap.visit_radius``); when every waypoint is visited it starts afresh.
"""

from __future__ import annotations

from bt_search.checks import did_you_mean
from bt_search.errors import GrammarError
from bt_search.runtime.leaf import Leaf, LeafFactory, Status
from bt_search.tree.model import Kind
from marine_sim.sensors import FOUND_MINE, FOUND_OBJECT, Contact
from marine_sim.world import World

SUCCESS, FAILURE, RUNNING = Status.SUCCESS, Status.FAILURE, Status.RUNNING
_EPS = 1e-9
_COMMS_INNER = 0.7  # go_to_comms aims this deep into the comms circle (fraction of radius)
_REGOAL = 1.0  # m: re-route when the goal moved more than this (a refined contact estimate)


# --- conditions ---------------------------------------------------------------------------------
class _Condition:
    __slots__ = ("world",)

    def __init__(self, world: World):
        self.world = world

    def tick(self) -> Status:
        raise NotImplementedError

    def halt(self) -> None:
        return None


class InComms(_Condition):
    def tick(self) -> Status:
        return SUCCESS if self.world.in_comms() else FAILURE


class AtSurface(_Condition):
    def tick(self) -> Status:
        return SUCCESS if self.world.vehicle.at_surface else FAILURE


class TargetFound(_Condition):
    def tick(self) -> Status:
        return SUCCESS if self.world.targets() else FAILURE


class MineFound(_Condition):
    def tick(self) -> Status:
        return SUCCESS if self.world.mines() else FAILURE


class IsArmed(_Condition):
    def tick(self) -> Status:
        return SUCCESS if self.world.mines() else FAILURE


class ObjectFound(_Condition):
    def tick(self) -> Status:
        return SUCCESS if self.world.objects() else FAILURE


class CarryingObject(_Condition):
    def tick(self) -> Status:
        return SUCCESS if self.world.carrying >= 0 else FAILURE


class LikelyTargetFound(_Condition):
    def tick(self) -> Status:
        return SUCCESS if self.world.likely() else FAILURE


# --- actions ------------------------------------------------------------------------------------
class _Action:
    """Freshness, pilot ownership and travel shared by the actions."""

    name = ""

    def __init__(self, world: World):
        self.world = world
        self._running = False
        self._goal: tuple[float, float] | None = None

    def tick(self) -> Status:
        status = self._tick(not self._running)
        if status is RUNNING:
            self._running = True
            self.world.running_action = self.name
        else:
            self._running = False
            self._goal = None
            self.world.vehicle.release(self)
        return status

    def halt(self) -> None:
        self._running = False
        self._goal = None
        self.world.vehicle.release(self)
        self._stop()

    def _tick(self, fresh: bool) -> Status:
        raise NotImplementedError

    def _stop(self) -> None:
        return None

    def _travel(self, gx: float, gy: float, replan: bool) -> float:
        """Head for ``(gx, gy)`` along the roadmap; returns the distance left."""
        w = self.world
        goal = self._goal
        if (replan or goal is None or w.vehicle.owner is not self
                or abs(goal[0] - gx) + abs(goal[1] - gy) > _REGOAL):
            w.vehicle.command(self, w.roadmap.route(w.x, w.y, gx, gy))
            self._goal = (gx, gy)
        return w.distance_to(gx, gy)


class GoToComms(_Action):
    name = "go_to_comms"

    def _tick(self, fresh: bool) -> Status:
        c = self.world.params.comms
        if self.world.distance_to(c.x, c.y) <= _COMMS_INNER * c.radius:
            return SUCCESS
        self._travel(c.x, c.y, fresh)
        return RUNNING


class Report(_Action):
    name = "report"

    def __init__(self, world: World):
        super().__init__(world)
        self._start = -1.0

    def _tick(self, fresh: bool) -> Status:
        w = self.world
        if fresh:
            self._start = -1.0
        if not w.targets() or not w.in_comms():
            return FAILURE
        w.vehicle.surface()
        c = w.params.comms
        self._travel(c.x, c.y, fresh)
        if not w.vehicle.at_surface:
            self._start = -1.0
            return RUNNING
        if self._start < 0.0:
            self._start = w.time
        if w.time - self._start >= w.params.work.report_s - _EPS:
            w.report()
            return SUCCESS
        return RUNNING


class _WorkAtContact(_Action):
    """Go to the nearest believed contact of one class, hold there, then do the work."""

    flag = FOUND_MINE
    work_time = "disarm_s"

    def __init__(self, world: World):
        super().__init__(world)
        self._target: Contact | None = None
        self._start = -1.0
        self._duration = float(getattr(world.params.work, self.work_time))

    def _candidates(self) -> list[Contact]:
        raise NotImplementedError

    def _finish(self, contact: Contact) -> bool:
        raise NotImplementedError

    def _applicable(self) -> bool:
        return True

    def _tick(self, fresh: bool) -> Status:
        w = self.world
        if fresh:
            self._target = None
        if not self._applicable():
            return FAILURE
        t = self._target
        replan = fresh
        if t is None or t.done or not t.flags & self.flag:
            t = w.nearest(self._candidates())
            self._start = -1.0
            replan = True
            if t is None:
                self._target = None
                return FAILURE
            self._target = t
        w.vehicle.dive()
        d = self._travel(t.x, t.y, replan)
        if d > w.params.work.work_radius or not w.vehicle.submerged:
            self._start = -1.0
            return RUNNING
        if self._start < 0.0:
            self._start = w.time
        if w.time - self._start >= self._duration - _EPS:
            self._target = None
            self._start = -1.0
            return SUCCESS if self._finish(t) else FAILURE
        return RUNNING

    def _stop(self) -> None:
        self._target = None
        self._start = -1.0


class Disarm(_WorkAtContact):
    name = "disarm"
    flag = FOUND_MINE
    work_time = "disarm_s"

    def _candidates(self) -> list[Contact]:
        return self.world.mines()

    def _finish(self, contact: Contact) -> bool:
        return self.world.disarm(contact)


class PickUp(_WorkAtContact):
    name = "pick_up"
    flag = FOUND_OBJECT
    work_time = "pick_up_s"

    def _applicable(self) -> bool:
        return self.world.carrying < 0

    def _candidates(self) -> list[Contact]:
        return self.world.objects()

    def _finish(self, contact: Contact) -> bool:
        return self.world.pick_up(contact)


class TakeToDropOff(_Action):
    name = "take_to_drop_off"

    def __init__(self, world: World):
        super().__init__(world)
        self._start = -1.0

    def _tick(self, fresh: bool) -> Status:
        w = self.world
        if fresh:
            self._start = -1.0
        if w.carrying < 0:
            return FAILURE
        z = w.params.drop_off
        w.vehicle.dive()
        if self._travel(z.x, z.y, fresh) > z.radius:
            self._start = -1.0
            return RUNNING
        if self._start < 0.0:
            self._start = w.time
        if w.time - self._start >= w.params.work.drop_off_s - _EPS:
            w.deliver()
            return SUCCESS
        return RUNNING


class GoToLikelyTarget(_Action):
    name = "go_to_likely_target"

    def __init__(self, world: World):
        super().__init__(world)
        self._target: Contact | None = None

    def _tick(self, fresh: bool) -> Status:
        w = self.world
        if fresh:
            self._target = None
        t = self._target
        likely = w.likely()
        if t is not None and t not in likely:
            self._target = None
            return SUCCESS  # resolved on the way: found, dismissed or handled
        replan = fresh
        if t is None:
            t = w.nearest(likely)
            if t is None:
                return FAILURE
            self._target = t
            replan = True
        w.vehicle.dive()
        d = self._travel(t.x, t.y, replan)
        if d <= w.params.work.inspect_range and w.vehicle.submerged:
            t.inspected = True
            w.changed()
            self._target = None
            return SUCCESS
        return RUNNING

    def _stop(self) -> None:
        self._target = None


class _Explore(_Action):
    """Waypoint-to-waypoint planners over the roadmap (always RUNNING)."""

    def __init__(self, world: World):
        super().__init__(world)
        self._node = -1

    def _next_node(self) -> int:
        raise NotImplementedError

    def _arrived(self) -> bool:
        return bool(self.world.visited[self._node])

    def _tick(self, fresh: bool) -> Status:
        w = self.world
        w.vehicle.dive()
        if fresh or self._node < 0 or self._arrived():
            self._node = self._next_node()
            self._goal = None
        x, y = w.roadmap.point(self._node)
        self._travel(x, y, False)
        return RUNNING

    def _stop(self) -> None:
        self._node = -1

    def _restart_if_done(self) -> None:
        w = self.world
        if w.n_visited >= w.roadmap.n:
            w.reset_visits()


class Coverage(_Explore):
    name = "coverage"

    def _next_node(self) -> int:
        w = self.world
        self._restart_if_done()
        order, visited = w.roadmap.coverage_order, w.visited
        i = w.sweep
        while i < len(order) and visited[order[i]]:
            i += 1
        if i >= len(order):  # the unvisited ones lie before the pointer
            i = 0
            while visited[order[i]]:
                i += 1
        w.sweep = i
        return order[i]


class ShortestPath(_Explore):
    name = "shortest_path"

    def _next_node(self) -> int:
        w = self.world
        self._restart_if_done()
        rm = w.roadmap
        dist = rm.distances(rm.nearest(w.x, w.y))
        visited = w.visited
        best, best_d = 0, float("inf")
        for i in range(rm.n):
            if not visited[i] and dist[i] < best_d:
                best, best_d = i, dist[i]
        return best


class RandomWalk(_Explore):
    name = "random_walk"

    def __init__(self, world: World):
        super().__init__(world)
        self._prev = -1

    def _arrived(self) -> bool:
        w = self.world
        x, y = w.roadmap.point(self._node)
        return w.distance_to(x, y) <= w.params.roadmap.visit_radius

    def _next_node(self) -> int:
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

    def _stop(self) -> None:
        self._node = -1
        self._prev = -1


ACTIONS: dict[str, type[_Action]] = {
    cls.name: cls for cls in (GoToComms, Report, Disarm, PickUp, TakeToDropOff,
                              GoToLikelyTarget, RandomWalk, ShortestPath, Coverage)
}
CONDITIONS: dict[str, type[_Condition]] = {
    "in_comms": InComms, "target_found": TargetFound, "at_surface": AtSurface,
    "mine_found": MineFound, "is_armed": IsArmed, "object_found": ObjectFound,
    "carrying_object": CarryingObject, "likely_target_found": LikelyTargetFound,
}


def leaf_factory(world: World) -> LeafFactory:
    """The factory ``(kind, name) -> Leaf`` binding the marine leaves to ``world``."""

    def factory(kind: Kind, name: str) -> Leaf:
        if kind is Kind.ACTION:
            action = ACTIONS.get(name)
            if action is None:
                raise GrammarError(f"unknown marine action {name!r}{did_you_mean(name, ACTIONS)};"
                                   f" known: {', '.join(ACTIONS)}")
            return action(world)
        if kind is Kind.CONDITION:
            cond = CONDITIONS.get(name)
            if cond is None:
                raise GrammarError(f"unknown marine condition {name!r}"
                                   f"{did_you_mean(name, CONDITIONS)}; known: "
                                   f"{', '.join(CONDITIONS)}")
            return cond(world)
        raise ValueError(f"not a leaf kind: {kind}")

    return factory
