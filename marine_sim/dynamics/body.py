"""The vehicle's pymunk body, and the state the vehicle holds outside it.

The vehicle is a pymunk dynamic body (a circle of :data:`VEHICLE_RADIUS`, ShapeFilter
category :data:`CAT_VEHICLE`). :class:`VehicleBody` reads and writes it through pymunk's
own C calls when it can (:data:`FAST_PYMUNK`, :class:`~marine_sim.dynamics.chipmunk.BodyAccess`)
and, between ticks of a vehicle nothing can collide with, holds its end state instead of
writing it into the body (:meth:`VehicleBody.sync` writes it; a round trip through the body
is exact). :class:`~marine_sim.dynamics.vehicle.Vehicle` adds the pilot, the depth and the
integrators.
"""

from __future__ import annotations

import copy
import math

import pymunk
from mypy_extensions import mypyc_attr

from marine_sim.dynamics.chipmunk import BodyAccess
from marine_sim.dynamics.chipmunk import lib as _lib

FAST_PYMUNK = _lib is not None
"""Read and write the body through pymunk's cffi library (``pymunk._chipmunk_cffi.lib``)
instead of the ``Body`` properties: the same Chipmunk calls, hence bit-identical results
(a test checks it), at about a third of the cost. Set to False before building a world to
use only the public API."""

CAT_VEHICLE = 0x10
"""ShapeFilter category of the vehicle; it collides with nothing (mask 0) unless the world
has obstacles (:class:`marine_sim.map.obstacles.Collider`)."""
VEHICLE_RADIUS = 1.0
"""m: the vehicle's circle."""

_UNBOUND = ("_state", "_angle", "_set_force", "_set_omega", "_set_velocity", "space_step",
            "_cbody", "_put")
"""The accessors :meth:`VehicleBody.bind` makes: a copy binds its own, never copies them."""


@mypyc_attr(allow_interpreted_subclasses=True)
class VehicleBody:
    """The vehicle's body in ``space``: at ``(x, y)``, heading ``heading`` (radians)."""

    def __init__(self, mass: float, space: pymunk.Space, x: float, y: float,
                 heading: float) -> None:
        body = pymunk.Body(mass, pymunk.moment_for_circle(mass, 0, VEHICLE_RADIUS))
        body.position = (x, y)
        body.angle = heading
        self._body = body
        # (x, y, vx, vy, angle, omega) as advance left it, not yet in the body (sync)
        self._held: tuple[float, float, float, float, float, float] | None = None
        self.shape = pymunk.Circle(body, VEHICLE_RADIUS)
        self.shape.sensor = True
        self.shape.filter = pymunk.ShapeFilter(categories=CAT_VEHICLE, mask=0)
        space.add(body, self.shape)
        self.bind(space)

    def bind(self, space: pymunk.Space | None) -> None:
        """Bind the body's accessors to ``space`` (the one the body is in; None: none).

        Chooses how the body is read and written (see :data:`FAST_PYMUNK`); call it again
        after copying the body into another space (:meth:`marine_sim.world.World.copy`).
        """
        acc = BodyAccess(self._body, space, FAST_PYMUNK)
        self.fast = acc.fast
        self._cbody = acc.cbody
        self._state = acc.state
        self._angle = acc.angle
        self._put = acc.put
        self._set_force = acc.set_force
        self._set_omega = acc.set_omega
        self._set_velocity = acc.set_velocity
        self.space_step = acc.space_step

    def __deepcopy__(self, memo: dict[int, object]) -> VehicleBody:
        cls = type(self)
        new = cls.__new__(cls)  # no __init__ (a compiled class is serializable)
        memo[id(self)] = new
        # A compiled class has no __dict__; it lists its attributes (its bases' too) in
        # __mypyc_attrs__.
        names = getattr(cls, "__mypyc_attrs__", None) or tuple(vars(self))
        for k in names:
            if k not in _UNBOUND and hasattr(self, k):
                setattr(new, k, copy.deepcopy(getattr(self, k), memo))
        new.bind(new._body.space)  # None when the body was copied without its space
        return new

    @property
    def body(self) -> pymunk.Body:
        """The vehicle's pymunk body, up to date (:meth:`sync`)."""
        self.sync()
        return self._body

    def sync(self) -> None:
        """Write the state :meth:`advance` holds into the body (nothing when it holds none)."""
        held = self._held
        if held is not None:
            self._held = None
            px, py, vx, vy, theta, omega = held
            self._put((px, py), theta, (vx, vy), omega)

    def state(self) -> tuple[float, float, float, float]:
        """The body's position and velocity now: ``(x, y, vx, vy)``."""
        held = self._held
        if held is not None:
            return held[0], held[1], held[2], held[3]
        return self._state()

    def heading_vector(self) -> tuple[float, float]:
        """The unit vector ``(cos, sin)`` of the body's heading now (the body's rotation):
        where the hull, hence a hull-mounted sonar, points (not the track while crabbing)."""
        self.sync()
        cbody = self._cbody
        if cbody is not None:
            r = _lib.cpBodyGetRotation(cbody)
            return r.x, r.y
        h = self._angle()
        return math.cos(h), math.sin(h)

    def position(self) -> tuple[float, float]:
        """Where the body is now."""
        held = self._held
        if held is not None:
            return held[0], held[1]
        cbody = self._cbody
        if cbody is not None:
            p = _lib.cpBodyGetPosition(cbody)
            return p.x, p.y
        px, py, _, _ = self._state()
        return px, py

    def _pose(self) -> tuple[float, float, float, float, float]:
        """The body's ``(x, y, vx, vy, angle)`` now."""
        cbody = self._cbody
        if cbody is not None:
            pos, vel = _lib.cpBodyGetPosition(cbody), _lib.cpBodyGetVelocity(cbody)
            return pos.x, pos.y, vel.x, vel.y, _lib.cpBodyGetAngle(cbody)
        px, py, vx, vy = self._state()
        return px, py, vx, vy, self._angle()

