"""pymunk's own cffi bindings to Chipmunk (``pymunk._chipmunk_cffi.lib``), when this pymunk
has them: the same C calls as the ``Body`` and ``Space`` properties and methods, without
building a ``Vec2d`` per call. ``lib`` is None on another pymunk layout (then only the
public API is used). :class:`BodyAccess` reads and writes a body either way."""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import Any

import pymunk

__all__ = ["CALLS", "BodyAccess", "lib"]

CALLS = ("cpBodyGetPosition", "cpBodyGetVelocity", "cpBodySetForce", "cpBodyGetAngle",
         "cpBodySetAngularVelocity", "cpSpaceStep", "cpBodyGetRotation", "cpBodySetVelocity",
         "cpBodySetPosition", "cpBodySetAngle")
"""The calls the simulator makes through ``lib``: all of them, or ``lib`` is None."""

lib: Any
try:
    from pymunk._chipmunk_cffi import lib
except ImportError:  # pragma: no cover - another pymunk layout
    lib = None
if lib is not None and not all(hasattr(lib, n) for n in CALLS):  # pragma: no cover
    lib = None


Vec = tuple[float, float]


class BodyAccess:
    """The calls reading and writing ``body`` in ``space`` (None: in none): through
    :data:`lib` when ``fast`` and the objects have their C handles (:attr:`cbody` is the
    body's then, else None), else through the public properties. Bit-identical either way
    (the same Chipmunk calls)."""

    def __init__(self, body: pymunk.Body, space: pymunk.Space | None, fast: bool):
        self.fast = (fast and lib is not None and space is not None and hasattr(body, "_body")
                     and hasattr(space, "_space"))
        self.cbody: object | None = None
        self.state: Callable[[], tuple[float, float, float, float]]
        """``(x, y, vx, vy)`` now."""
        self.angle: Callable[[], float]
        self.set_force: Callable[[Vec], None]
        self.set_omega: Callable[[float], None]
        self.set_velocity: Callable[[Vec], None]
        self.put: Callable[[Vec, float, Vec, float], None]
        """Set the position, angle, velocity and angular velocity."""
        self.space_step: Callable[[float], None]
        if self.fast and space is not None:
            cbody = self.cbody = body._body
            get_p, get_v, set_v = lib.cpBodyGetPosition, lib.cpBodyGetVelocity, \
                lib.cpBodySetVelocity
            set_p, set_a, set_w = lib.cpBodySetPosition, lib.cpBodySetAngle, \
                lib.cpBodySetAngularVelocity

            def state() -> tuple[float, float, float, float]:
                p = get_p(cbody)
                v = get_v(cbody)
                return p.x, p.y, v.x, v.y

            def put(p: Vec, a: float, v: Vec, w: float) -> None:
                set_p(cbody, p)
                set_a(cbody, a)
                set_v(cbody, v)
                set_w(cbody, w)

            self.state, self.put = state, put
            self.angle = partial(lib.cpBodyGetAngle, cbody)
            self.set_force = partial(lib.cpBodySetForce, cbody)
            self.set_omega = partial(set_w, cbody)
            self.set_velocity = partial(set_v, cbody)
            self.space_step = partial(lib.cpSpaceStep, space._space)
            return

        def state_public() -> tuple[float, float, float, float]:
            px, py = body.position
            vx, vy = body.velocity
            return px, py, vx, vy

        def set_force(f: Vec) -> None:
            body.force = f

        def set_omega(w: float) -> None:
            body.angular_velocity = w

        def set_velocity(v: Vec) -> None:
            body.velocity = v

        def put_public(p: Vec, a: float, v: Vec, w: float) -> None:
            body.position, body.angle, body.velocity, body.angular_velocity = p, a, v, w

        self.state, self.put, self.angle = state_public, put_public, lambda: body.angle
        self.set_force, self.set_omega, self.set_velocity = set_force, set_omega, set_velocity
        self.space_step = space.step if space is not None else _no_space


def _no_space(dt: float) -> None:
    raise RuntimeError("this vehicle's body is in no space: copy whole worlds (World.copy)")
