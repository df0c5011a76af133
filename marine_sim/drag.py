"""The vehicle's motion over one control period, integrated exactly or by a fine reference.

Over a control period of ``h`` seconds the pilot holds its command: thrust ``T`` (N) along
the heading, and the heading turning at a constant rate ``omega`` from ``theta0``. With
``u = v - c`` the velocity relative to the water, the vehicle obeys::

    m du/dt = T e^{i (theta0 + omega t)} - (c1 + c2 |u|) u        (complex plane: x + i y)

:func:`exact_period` integrates this in closed form for a drag coefficient ``k`` and a
current ``c`` held over the period: with ``a = k / m`` and ``F = (T / m) e^{i theta0}``,

    u(t) = u0 e^{-a t} + F (e^{i omega t} - e^{-a t}) / (a + i omega)

and the displacement ``c h + integral_0^h u dt`` in closed form too. Quadratic drag and a
current that varies in space are taken in two passes (predictor-corrector): the first with
``k`` at ``|u0|`` and the current at the start, the second with ``k`` at the Simpson mean
of ``|u|`` over the first pass's trajectory (start, middle, end) and the current at its
predicted midpoint. The result is unconditionally stable (any ``h``) and exact for linear
drag in a uniform current.

:func:`reference_period` integrates the same equation, with ``|u|`` and the current
re-evaluated continuously, by classical Runge-Kutta (RK4) in ``substeps`` steps: the
fine-step reference the tests hold :func:`exact_period` to (a position error bound over
whole episodes' routes, :mod:`tests.marine_sim.test_drag`).
"""

from __future__ import annotations

import cmath
import math
from collections.abc import Callable

__all__ = ["Period", "exact_period", "held_command", "reference_period"]

Period = tuple[float, float, float, float, float]
"""``(dx, dy, vx, vy, distance)``: the displacement over the period, the ground velocity at
its end and the distance travelled over ground during it."""

CurrentAt = Callable[[float, float, float], tuple[float, float]]
"""The water velocity at ``(x, y)`` at ``s`` seconds into the period (depth included)."""


def held_command(tx: float, ty: float, theta: float, max_turn: float, h: float,
                 max_thrust: float) -> tuple[float, float]:
    """The ``(thrust, omega)`` the pilot holds for a period of ``h`` seconds from heading
    ``theta`` when it wants the force ``(tx, ty)``: turn towards it (at most ``max_turn``
    radians in the period) and thrust, forward only and at most ``max_thrust``, by the
    wanted force's component along the heading at mid-period."""
    if tx * tx + ty * ty <= 1e-12:
        return 0.0, 0.0
    ch, sh = math.cos(theta), math.sin(theta)
    err = math.atan2(ty * ch - tx * sh, tx * ch + ty * sh)  # heading error in (-pi, pi]
    if err > max_turn:
        err = max_turn
    elif err < -max_turn:
        err = -max_turn
    mid = theta + 0.5 * err
    thrust = tx * math.cos(mid) + ty * math.sin(mid)
    return (0.0 if thrust < 0.0 else min(thrust, max_thrust)), err / h


def exact_period(px: float, py: float, vx: float, vy: float, c0: complex,
                 current: CurrentAt | None, thrust: float, theta0: float, omega: float,
                 h: float, mass: float, c1: float, c2: float) -> Period:
    """The period from ``(px, py)`` at ground velocity ``(vx, vy)`` in closed form (two
    passes, see the module docstring); ``c0`` is the current at the start, ``current`` the
    current during the period (None: ``c0`` throughout).

    Written out in local complex numbers (it runs every control period); the rotation
    terms depend only on ``omega`` and are shared by the two passes.
    """
    v0 = complex(vx, vy)
    u0 = v0 - c0
    f = cmath.rect(thrust / mass, theta0)
    z = omega * h
    if -1e-6 < z < 1e-6:  # e^{i omega t} ~ 1 + i omega t
        rot_m = complex(1.0, 0.5 * z)
        rot_h = complex(1.0, z)
        turn = complex(h, 0.5 * z * h)  # integral_0^h e^{i omega t} dt
    else:
        rot_m = cmath.exp(0.5j * z)
        rot_h = rot_m * rot_m
        turn = (rot_h - 1.0) / (1j * omega)
    iw = 1j * omega
    # predictor: drag at |u0|, current at the start
    n0 = abs(u0)
    a = (c1 + c2 * n0) / mass
    e_m = math.exp(-0.5 * a * h)
    e_h = e_m * e_m
    g = f / (a + iw)
    um = u0 * e_m + g * (rot_m - e_m)
    uh = u0 * e_h + g * (rot_h - e_h)
    # corrector: drag at the Simpson mean speed, current at the predicted midpoint
    a = (c1 + c2 * (n0 + 4.0 * abs(um) + abs(uh)) / 6.0) / mass
    c = c0
    if current is not None:
        decay = (1.0 - e_h) / a
        mid = 0.5 * (u0 * decay + g * (turn - decay) + c0 * h)
        cx, cy = current(px + mid.real, py + mid.imag, 0.5 * h)
        c = complex(cx, cy)
        u0 = v0 - c
    e_m = math.exp(-0.5 * a * h)
    e_h = e_m * e_m
    g = f / (a + iw)
    decay = (1.0 - e_h) / a  # integral_0^h e^{-a t} dt
    d = u0 * decay + g * (turn - decay) + c * h
    v_m = u0 * e_m + g * (rot_m - e_m) + c
    v_h = u0 * e_h + g * (rot_h - e_h) + c
    dist = (abs(v0) + 4.0 * abs(v_m) + abs(v_h)) * h / 6.0
    return d.real, d.imag, v_h.real, v_h.imag, dist


def reference_period(px: float, py: float, vx: float, vy: float, c0: complex,
                     current: CurrentAt | None, thrust: float, theta0: float, omega: float,
                     h: float, mass: float, c1: float, c2: float,
                     substeps: int = 200) -> Period:
    """The same period by RK4 in ``substeps`` steps, the drag and current re-evaluated at
    every stage."""
    if current is None:
        steady = (c0.real, c0.imag)

        def current(x: float, y: float, s: float) -> tuple[float, float]:
            return steady
    f = thrust / mass
    inv_m = 1.0 / mass

    def deriv(s: float, x: float, y: float, u: float, w: float) -> tuple[float, float, float,
                                                                         float]:
        cx, cy = current(x, y, s)
        ux, uy = u - cx, w - cy
        k = (c1 + c2 * math.sqrt(ux * ux + uy * uy)) * inv_m
        th = theta0 + omega * s
        return u, w, f * math.cos(th) - k * ux, f * math.sin(th) - k * uy

    x, y, u, w = px, py, vx, vy
    dt = h / substeps
    dist = 0.0
    for i in range(substeps):
        s = i * dt
        speed0 = math.hypot(u, w)
        k1 = deriv(s, x, y, u, w)
        k2 = deriv(s + 0.5 * dt, x + 0.5 * dt * k1[0], y + 0.5 * dt * k1[1],
                   u + 0.5 * dt * k1[2], w + 0.5 * dt * k1[3])
        k3 = deriv(s + 0.5 * dt, x + 0.5 * dt * k2[0], y + 0.5 * dt * k2[1],
                   u + 0.5 * dt * k2[2], w + 0.5 * dt * k2[3])
        k4 = deriv(s + dt, x + dt * k3[0], y + dt * k3[1], u + dt * k3[2], w + dt * k3[3])
        x += dt / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        y += dt / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        u += dt / 6.0 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
        w += dt / 6.0 * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3])
        dist += 0.5 * (speed0 + math.hypot(u, w)) * dt
    return x - px, y - py, u, w, dist
