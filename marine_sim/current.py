"""The water current field: uniform drift, linear shear, eddies, optional tidal variation.

``CurrentField.at(x, y, t)`` gives the water velocity (m/s) at a point and time, at depth;
the vehicle scales it by the surface factor near the surface. It is evaluated every physics
step, so it is written in plain floats (no numpy, no allocations beyond the result tuple).

Components (see :mod:`marine_sim.params` for the keys):

- uniform drift ``speed`` towards ``direction_deg``;
- shear: the along-flow speed grows by ``shear`` (1/s) per metre to the left of the flow,
  measured from the area centre;
- eddies: tangential speed ``v(r) = speed * (r/R) * exp((1 - (r/R)^2) / 2)``, which peaks at
  ``speed`` at ``r = R`` and is negligible past ``4 R`` (cut off there);
- tide: the uniform and shear parts are scaled by ``1 - a + a cos(2 pi t / T + phase)``.
"""

from __future__ import annotations

import math

from marine_sim.params import CurrentParams

_CUTOFF = 4.0  # eddies are ignored beyond this many radii (their speed is < 0.3% of peak)


class CurrentField:
    """Water velocity as a function of position and time."""

    __slots__ = ("_amp", "_cx", "_cy", "_dx", "_dy", "_eddies", "_omega", "_phase", "_shear",
                 "_speed", "_tidal", "params", "steady")

    def __init__(self, params: CurrentParams, width: float, height: float):
        self.params = params
        a = math.radians(params.direction_deg)
        self._dx, self._dy = math.cos(a), math.sin(a)
        self._speed = params.speed
        self._shear = params.shear
        self._cx, self._cy = 0.5 * width, 0.5 * height
        self._tidal = params.tidal_period_s > 0.0 and params.tidal_amplitude > 0.0
        self._omega = 2 * math.pi / params.tidal_period_s if params.tidal_period_s > 0 else 0.0
        self._phase = math.radians(params.tidal_phase_deg)
        self._amp = params.tidal_amplitude
        # (x, y, 1/R, speed * sqrt(e) / R, (cutoff * R)^2)
        self._eddies = tuple(
            (v.x, v.y, 1.0 / v.radius, v.speed * math.exp(0.5) / v.radius,
             (_CUTOFF * v.radius) ** 2)
            for v in params.vortices
        )
        self.steady = not (self._tidal or self._shear or self._eddies)
        """True when the current is the same everywhere, always."""

    def tide(self, t: float) -> float:
        """The tidal factor scaling the uniform and shear parts at time ``t``."""
        if not self._tidal:
            return 1.0
        return 1.0 - self._amp + self._amp * math.cos(self._omega * t + self._phase)

    def at(self, x: float, y: float, t: float) -> tuple[float, float]:
        """Water velocity (m/s) at ``(x, y)`` and time ``t``, at depth."""
        dx, dy = self._dx, self._dy
        s = self._speed
        if self._shear:
            # offset to the left of the flow direction, from the centre
            s += self._shear * (-(x - self._cx) * dy + (y - self._cy) * dx)
        if self._tidal:
            s *= 1.0 - self._amp + self._amp * math.cos(self._omega * t + self._phase)
        u, v = s * dx, s * dy
        for ex, ey, inv_r, k, cut2 in self._eddies:
            rx, ry = x - ex, y - ey
            r2 = rx * rx + ry * ry
            if r2 < cut2:
                # v_theta / r = speed * sqrt(e) / R * exp(-r^2 / 2R^2); tangential = (-ry, rx)
                f = k * math.exp(-0.5 * r2 * inv_r * inv_r)
                u -= f * ry
                v += f * rx
        return u, v

    def bound(self, width: float, height: float) -> float:
        """An upper bound of the speed anywhere, any time (see ``CurrentParams``)."""
        return self.params.max_speed_bound(width, height)
