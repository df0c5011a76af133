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

import math
from collections.abc import Callable

from marine_sim.dynamics.kernels import held_command, period_correct, period_predict

__all__ = ["Period", "exact_period", "held_command", "reference_period"]

Period = tuple[float, float, float, float, float]
"""``(dx, dy, vx, vy, distance)``: the displacement over the period, the ground velocity at
its end and the distance travelled over ground during it."""

CurrentAt = Callable[[float, float, float], tuple[float, float]]
"""The water velocity at ``(x, y)`` at ``s`` seconds into the period (depth included)."""


def exact_period(px: float, py: float, vx: float, vy: float, c0: complex,
                 current: CurrentAt | None, thrust: float, theta0: float, omega: float,
                 h: float, mass: float, c1: float, c2: float) -> Period:
    """The period from ``(px, py)`` at ground velocity ``(vx, vy)`` in closed form (two
    passes, see the module docstring); ``c0`` is the current at the start, ``current`` the
    current during the period (None: ``c0`` throughout).

    The passes are compiled (:func:`marine_sim.dynamics.kernels.period_predict`,
    :func:`~marine_sim.dynamics.kernels.period_correct`, written in real arithmetic; the vehicle
    runs a whole period in one call, :func:`marine_sim.dynamics.kernels.control_period`).
    """
    cx, cy = c0.real, c0.imag
    a, mx, my = period_predict(vx, vy, cx, cy, thrust, theta0, omega, h, mass, c1, c2)
    if current is not None:
        cx, cy = current(px + mx, py + my, 0.5 * h)
    return period_correct(vx, vy, cx, cy, thrust, theta0, omega, h, mass, a)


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
