"""The water current field: uniform drift, linear shear, eddies, optional tidal variation.

``CurrentField.at(x, y, t)`` gives the water velocity (m/s) at a point and time, at depth;
the vehicle scales it by the surface factor near the surface. It is evaluated every physics
step, so it is compiled (:func:`marine_sim.dynamics.kernels.current_at`, reading the field's numbers
from :attr:`CurrentField.kernel`).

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

import numpy as np
from mypy_extensions import mypyc_attr

from marine_sim.dynamics.jit import data
from marine_sim.dynamics.kernels import current_at
from marine_sim.params import CurrentParams

_CUTOFF = 4.0  # eddies are ignored beyond this many radii (their speed is < 0.3% of peak)


@mypyc_attr(allow_interpreted_subclasses=True)
class CurrentField:
    """Water velocity as a function of position and time."""

    __slots__ = ("kernel", "params", "steady")

    def __init__(self, params: CurrentParams, width: float, height: float):
        self.params = params
        a = math.radians(params.direction_deg)
        tidal = params.tidal_period_s > 0.0 and params.tidal_amplitude > 0.0
        omega = 2 * math.pi / params.tidal_period_s if params.tidal_period_s > 0 else 0.0
        # per eddy: x, y, 1/R, speed * sqrt(e) / R, (cutoff * R)^2
        eddies = [(v.x, v.y, 1.0 / v.radius, v.speed * math.exp(0.5) / v.radius,
                   (_CUTOFF * v.radius) ** 2) for v in params.vortices]
        head = [math.cos(a), math.sin(a), params.speed, params.shear, 0.5 * width,
                0.5 * height, float(tidal), params.tidal_amplitude, omega,
                math.radians(params.tidal_phase_deg)]
        self.kernel = data(np.array(head + [v for e in eddies for v in e], dtype=np.float64))
        """The field's numbers, as :func:`~marine_sim.dynamics.kernels.current_at` reads them."""
        self.steady = not (tidal or params.shear or eddies)
        """True when the current is the same everywhere, always."""

    def at(self, x: float, y: float, t: float) -> tuple[float, float]:
        """Water velocity (m/s) at ``(x, y)`` and time ``t``, at depth."""
        return current_at(self.kernel, float(x), float(y), float(t))

    def bound(self, width: float, height: float) -> float:
        """An upper bound of the speed anywhere, any time (see ``CurrentParams``)."""
        return self.params.max_speed_bound(width, height)
