"""Obstacles the vehicle can hit: their geometry, their pymunk shapes, and the vehicle's
motion against them.

:class:`Obstacles` is one world's shapes (``task_params.obstacles``,
:mod:`marine_sim.params.obstacles`), immutable and shared by its episodes: the free-space
queries the layout uses (:meth:`~Obstacles.free` for a point, :meth:`~Obstacles.clear` for a
segment, each with a clearance; :meth:`~Obstacles.near` a cheap bounding-box test) and
:meth:`~Obstacles.add_to`, which puts them on a pymunk space as static shapes (category
:data:`CAT_OBSTACLE`, no friction, no bounce).

:class:`Collider` is one episode's vehicle against them. It makes the vehicle's circle
(radius :data:`~marine_sim.dynamics.body.VEHICLE_RADIUS`) solid, colliding with obstacles only,
and steps the control periods. Under the ``exact`` and ``reference`` integrators a period
whose planned path (the segment to the period's end, padded by the vehicle's radius and
:data:`SUBSTEP_M`) comes near an obstacle is stepped in pymunk substeps of at most
:data:`SUBSTEP_M` of travel at twice the vehicle's ``max_speed`` (more than its ground speed
reaches: the current is slower), so the 2 m vehicle cannot tunnel through a thin pier;
always as many, since pymunk warm-starts a contact from the step before, scaled by the ratio
of the step lengths. When a contact changed the body's velocity, the vehicle keeps pymunk's
post-contact velocity instead of the planned end velocity, and a period that starts
touching an obstacle loses the part of its planned motion into it (so a current pushing
into an obstacle holds the vehicle against it, sliding along it without friction). Under
``stepped`` each physics step is a pymunk step as before. A *collision* is a contact
beginning: the vehicle's centre within its radius plus :data:`CONTACT_M` of an obstacle
after a step, not so after the step before; each costs ``collision.penalty`` of reward and,
with ``collision.end_episode``, ends the episode. Without obstacles there is no collider:
the vehicle collides with nothing (mask 0), as before.
"""

from __future__ import annotations

import math

import pymunk

from marine_sim.dynamics.body import CAT_VEHICLE, VEHICLE_RADIUS
from marine_sim.dynamics.vehicle import Vehicle
from marine_sim.params import CollisionParams, Obstacle

__all__ = ["CAT_OBSTACLE", "CONTACT_M", "SUBSTEP_M", "Collider", "Obstacles"]

CAT_OBSTACLE = 0x20
"""ShapeFilter category of the obstacles; they collide with the vehicle only."""
SUBSTEP_M = 0.5
"""m: the most a pymunk substep moves the vehicle near an obstacle."""
CONTACT_M = 0.05
"""m: the vehicle touches an obstacle when its centre is this close to its radius from it."""
_SLOP = 0.02  # m: pymunk's allowed overlap of shapes in contact (the space's collision_slop)


def _point_box(px: float, py: float, box: tuple[float, ...]) -> float:
    """The signed distance from ``(px, py)`` to a box ``(cx, cy, ux, uy, hw, hh)`` (< 0 inside)."""
    cx, cy, ux, uy, hw, hh = box
    dx, dy = px - cx, py - cy
    a = abs(dx * ux + dy * uy) - hw
    b = abs(-dx * uy + dy * ux) - hh
    if a <= 0.0 and b <= 0.0:
        return max(a, b)
    return math.hypot(max(a, 0.0), max(b, 0.0))


def _point_segment(px: float, py: float, x0: float, y0: float, x1: float, y1: float) -> float:
    dx, dy = x1 - x0, y1 - y0
    ll = dx * dx + dy * dy
    t = 0.0 if ll <= 0.0 else max(0.0, min(1.0, ((px - x0) * dx + (py - y0) * dy) / ll))
    return math.hypot(px - x0 - t * dx, py - y0 - t * dy)


def _segment_box(x0: float, y0: float, x1: float, y1: float, box: tuple[float, ...]) -> float:
    """The distance between a segment and a box (0 when they meet)."""
    cx, cy, ux, uy, hw, hh = box
    # the segment in the box's frame; Liang-Barsky clipping tells whether they meet
    ax, ay = (x0 - cx) * ux + (y0 - cy) * uy, -(x0 - cx) * uy + (y0 - cy) * ux
    bx, by = (x1 - cx) * ux + (y1 - cy) * uy, -(x1 - cx) * uy + (y1 - cy) * ux
    t0, t1 = 0.0, 1.0
    meets = True
    for p, q in ((-(bx - ax), ax + hw), (bx - ax, hw - ax), (-(by - ay), ay + hh),
                 (by - ay, hh - ay)):
        if p == 0.0:
            if q < 0.0:
                meets = False
                break
        else:
            r = q / p
            if p < 0.0:
                t0 = max(t0, r)
            else:
                t1 = min(t1, r)
            if t0 > t1:
                meets = False
                break
    if meets:
        return 0.0
    best = min(_point_box(x0, y0, box), _point_box(x1, y1, box))
    for sx, sy in ((hw, hh), (hw, -hh), (-hw, hh), (-hw, -hh)):
        best = min(best, _point_segment(sx, sy, ax, ay, bx, by))
    return best


class Obstacles:
    """One world's obstacles: free-space queries and pymunk shapes (immutable)."""

    def __init__(self, items: tuple[Obstacle, ...]):
        self.items = items
        self.discs: list[tuple[float, float, float]] = []
        self.boxes: list[tuple[float, float, float, float, float, float]] = []
        self.bounds: list[tuple[float, float, float, float]] = []
        """Each obstacle's bounding box ``(x0, y0, x1, y1)``."""
        for o in items:
            if o.is_disc:
                self.discs.append((o.x, o.y, o.radius))
                self.bounds.append((o.x - o.radius, o.y - o.radius, o.x + o.radius,
                                    o.y + o.radius))
            else:
                a = math.radians(o.angle_deg)
                ux, uy = math.cos(a), math.sin(a)
                hw, hh = 0.5 * o.width, 0.5 * o.height
                self.boxes.append((o.x, o.y, ux, uy, hw, hh))
                ex, ey = abs(ux) * hw + abs(uy) * hh, abs(uy) * hw + abs(ux) * hh
                self.bounds.append((o.x - ex, o.y - ey, o.x + ex, o.y + ey))

    def __len__(self) -> int:
        return len(self.items)

    def distance(self, x: float, y: float) -> float:
        """The signed distance from ``(x, y)`` to the nearest obstacle (< 0 inside one)."""
        best = math.inf
        for cx, cy, r in self.discs:
            best = min(best, math.hypot(x - cx, y - cy) - r)
        for box in self.boxes:
            best = min(best, _point_box(x, y, box))
        return best

    def normal(self, x: float, y: float) -> tuple[float, float, float]:
        """``(d, nx, ny)``: the signed distance to the nearest obstacle and the unit normal
        pointing out of it towards ``(x, y)``."""
        best = (math.inf, 1.0, 0.0)
        for cx, cy, r in self.discs:
            dx, dy = x - cx, y - cy
            h = math.hypot(dx, dy)
            if h - r < best[0]:
                best = (h - r, dx / h, dy / h) if h > 0.0 else (-r, 1.0, 0.0)
        for box in self.boxes:
            d = _point_box(x, y, box)
            if d < best[0]:
                cx, cy, ux, uy, hw, hh = box
                a, b = (x - cx) * ux + (y - cy) * uy, -(x - cx) * uy + (y - cy) * ux
                if d > 0.0:  # from the nearest point of the box
                    la = a - max(-hw, min(hw, a))
                    lb = b - max(-hh, min(hh, b))
                else:  # out through the nearest side
                    la, lb = ((math.copysign(1.0, a), 0.0) if hw - abs(a) <= hh - abs(b)
                              else (0.0, math.copysign(1.0, b)))
                h = math.hypot(la, lb)
                best = (d, (la * ux - lb * uy) / h, (la * uy + lb * ux) / h)
        return best

    def free(self, x: float, y: float, clearance: float = 0.0) -> bool:
        """``(x, y)`` is farther than ``clearance`` from every obstacle."""
        return self.distance(x, y) > clearance

    def clear(self, x0: float, y0: float, x1: float, y1: float, clearance: float = 0.0) -> bool:
        """The segment from ``(x0, y0)`` to ``(x1, y1)`` stays farther than ``clearance``
        from every obstacle."""
        lo_x, hi_x = min(x0, x1) - clearance, max(x0, x1) + clearance
        lo_y, hi_y = min(y0, y1) - clearance, max(y0, y1) + clearance
        for cx, cy, r in self.discs:
            if (cx + r >= lo_x and cx - r <= hi_x and cy + r >= lo_y and cy - r <= hi_y
                    and _point_segment(cx, cy, x0, y0, x1, y1) <= r + clearance):
                return False
        for box in self.boxes:
            if _segment_box(x0, y0, x1, y1, box) <= clearance:
                return False
        return True

    def near(self, x0: float, y0: float, x1: float, y1: float) -> bool:
        """Some obstacle's bounding box meets the box ``[x0, x1] x [y0, y1]``."""
        for bx0, by0, bx1, by1 in self.bounds:
            if bx0 <= x1 and x0 <= bx1 and by0 <= y1 and y0 <= by1:
                return True
        return False

    def polygons(self) -> list[list[tuple[float, float]]]:
        """Each box's corners, counter-clockwise."""
        return [[(cx + sx * ux - sy * uy, cy + sx * uy + sy * ux)
                 for sx, sy in ((hw, hh), (-hw, hh), (-hw, -hh), (hw, -hh))]
                for cx, cy, ux, uy, hw, hh in self.boxes]

    def add_to(self, space: pymunk.Space) -> None:
        """The obstacles as static shapes on ``space``'s static body."""
        shapes: list[pymunk.Shape] = []
        body = space.static_body
        for cx, cy, r in self.discs:
            shapes.append(pymunk.Circle(body, r, offset=(cx, cy)))
        for corners in self.polygons():
            shapes.append(pymunk.Poly(body, corners))
        for s in shapes:
            s.friction = 0.0
            s.elasticity = 0.0
            s.filter = pymunk.ShapeFilter(categories=CAT_OBSTACLE, mask=CAT_VEHICLE)
        space.add(*shapes)


class Collider:
    """One episode's vehicle against the world's obstacles (see the module docstring)."""

    def __init__(self, obstacles: Obstacles, vehicle: Vehicle, space: pymunk.Space,
                 collision: CollisionParams):
        self.obstacles = obstacles
        self.vehicle = vehicle
        self.penalty = collision.penalty
        self.end_episode = collision.end_episode
        self.collisions = 0
        self.touching = False
        space.collision_slop = _SLOP
        obstacles.add_to(space)
        shape = vehicle.shape
        shape.sensor = False
        shape.friction = 0.0
        shape.elasticity = 0.0
        shape.filter = pymunk.ShapeFilter(categories=CAT_VEHICLE, mask=CAT_OBSTACLE)
        self._reach = shape.radius + CONTACT_M
        self._substeps = max(1, math.ceil(2.0 * vehicle.params.max_speed * vehicle.dt
                                          / SUBSTEP_M))

    def period(self, dt: float) -> float:
        """Step the period :meth:`Vehicle.begin_period` planned (``exact``, ``reference``),
        in substeps near an obstacle; returns the reward the collisions cost."""
        v = self.vehicle
        x, y, vx, vy = v.state()
        ex, ey = x + vx * dt, y + vy * dt
        pad = VEHICLE_RADIUS + SUBSTEP_M
        if not self.obstacles.near(min(x, ex) - pad, min(y, ey) - pad, max(x, ex) + pad,
                                   max(y, ey) + pad):
            v.space_step(dt)
            v.end_period()
            self.touching = False  # farther than its radius and SUBSTEP_M from every one
            return 0.0
        held = False
        if self.touching:  # the planned motion loses its part into the obstacle touched
            d, nx, ny = self.obstacles.normal(x, y)
            into = vx * nx + vy * ny
            if d <= self._reach and into < 0.0:
                vx, vy = vx - into * nx, vy - into * ny
                v.body.velocity = (vx, vy)
                held = True
        k = self._substeps
        h = dt / k
        for _ in range(k):
            v.space_step(h)
        _, _, wx, wy = v.state()
        if not held and wx == vx and wy == vy:  # no contact: the planned end velocity
            v.end_period()
        return self._contact()

    def stepped(self, dt: float) -> float:
        """One physics step under the ``stepped`` integrator (forces already set); returns
        the reward the collisions cost."""
        self.vehicle.space_step(dt)
        return self._contact()

    def _contact(self) -> float:
        x, y = self.vehicle.position()
        was, self.touching = self.touching, self.obstacles.distance(x, y) <= self._reach
        if self.touching and not was:
            self.collisions += 1
            return self.penalty
        return 0.0
