"""The vehicle's pymunk body, and the state the vehicle holds outside it.

The vehicle is a pymunk dynamic body (a circle of :data:`VEHICLE_RADIUS`, ShapeFilter
category :data:`CAT_VEHICLE`). :class:`VehicleBody` reads and writes it, and steps its
space, through pymunk's own C calls (:mod:`marine_sim.dynamics.chipmunk`: one path, bit for
bit the public ``Body`` properties) and, between ticks of a vehicle nothing can collide
with, holds its end state instead of writing it into the body (:meth:`VehicleBody.sync`
writes it; a round trip through the body is exact).
:class:`~marine_sim.dynamics.vehicle.Vehicle` adds the pilot, the depth and the
integrators.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from functools import partial

import pymunk
from mypy_extensions import mypyc_attr

from marine_sim.dynamics.chipmunk import lib as _lib

CAT_VEHICLE = 0x10
"""ShapeFilter category of the vehicle; it collides with nothing (mask 0) unless the world
has obstacles (:class:`marine_sim.map.obstacles.Collider`)."""
VEHICLE_RADIUS = 1.0
"""m: the vehicle's circle."""

_UNBOUND = ("_cbody", "space_step")
"""The C handles :meth:`VehicleBody.bind` takes: a copy binds its own, never copies them."""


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
        """Take the body's C handle and ``space``'s step (the space the body is in; None:
        none); call it again after copying the body into another space
        (:meth:`marine_sim.world.World.copy`)."""
        self._cbody: object = self._body._body
        self.space_step: Callable[[float], None] = (
            _no_space if space is None else partial(_lib.cpSpaceStep, space._space))
        """Step the space by ``dt`` (a callable attribute: :mod:`marine_sim.pymunk_calls`
        wraps it to record the steps)."""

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
            cbody = self._cbody
            _lib.cpBodySetPosition(cbody, (px, py))
            _lib.cpBodySetAngle(cbody, theta)
            _lib.cpBodySetVelocity(cbody, (vx, vy))
            _lib.cpBodySetAngularVelocity(cbody, omega)

    def state(self) -> tuple[float, float, float, float]:
        """The body's position and velocity now: ``(x, y, vx, vy)``."""
        held = self._held
        if held is not None:
            return held[0], held[1], held[2], held[3]
        cbody = self._cbody
        p, v = _lib.cpBodyGetPosition(cbody), _lib.cpBodyGetVelocity(cbody)
        return p.x, p.y, v.x, v.y

    def heading_vector(self) -> tuple[float, float]:
        """The unit vector ``(cos, sin)`` of the body's heading now (the body's rotation):
        where the hull, hence a hull-mounted sonar, points (not the track while crabbing).

        From the held state without writing it (:meth:`sync` would, four C calls a tick):
        chipmunk's rotation of an angle set is ``(cos a, sin a)`` of the same double
        (``cpBodySetAngle``'s transform), so the two paths agree bit for bit (a test holds
        it)."""
        held = self._held
        if held is not None:
            theta = held[4]
            return math.cos(theta), math.sin(theta)
        r = _lib.cpBodyGetRotation(self._cbody)
        return r.x, r.y

    def position(self) -> tuple[float, float]:
        """Where the body is now."""
        held = self._held
        if held is not None:
            return held[0], held[1]
        p = _lib.cpBodyGetPosition(self._cbody)
        return p.x, p.y

    def _pose(self) -> tuple[float, float, float, float, float]:
        """The body's ``(x, y, vx, vy, angle)`` now."""
        cbody = self._cbody
        p, v = _lib.cpBodyGetPosition(cbody), _lib.cpBodyGetVelocity(cbody)
        return p.x, p.y, v.x, v.y, _lib.cpBodyGetAngle(cbody)


def _no_space(dt: float) -> None:
    raise RuntimeError("this vehicle's body is in no space: copy whole worlds (World.copy)")
