"""The belief's prior for a new contact, and forgetting towards it (``belief.model``,
``belief.decay_s``); the Bayes update itself is in :mod:`marine_sim.sensors`.

**fixed** (the default): every new contact starts from ``belief.prior``, its ``nothing``
split into clutter and empty by ``clutter_share``.

**calibrated**: a new contact starts from the chance that a thing of each kind, not yet
detected, lies in the detection's gate disc of radius ``g``:
``P(k) = rho_k * u(x) * pi * g^2``, with ``rho_k`` the scenario's expected count of kind
``k`` per m^2 of the area the entities are placed in (clutter included) and ``u(x)`` the
share of things at the detection's spot ``x`` that earlier looks would have missed (the
search-effort map: 1 everywhere at the start; a look from ``v`` multiplies it, cell by cell,
by ``1 - p_d(|x - v|)``); ``P(empty)`` is the rest. The false-alarm likelihood ``q_fa`` of
the update is over the same disc, so the posterior after one detection is the share of such
detections that the scenario's undetected entities and its false alarms produce. The map has
cells of ``max(5, r0 / 4)`` m; a look is applied from the centre of the vehicle's cell.

**Forgetting** (``decay_s`` = ``tau`` > 0, either model). Between looks the belief is
predicted forward by stabilised exponential forgetting towards the prior ``pi`` of an
unsearched gate of radius ``belief.gate``:
``p_h(t + dt) ~ p_h(t)^a * pi_h^(1 - a)`` with ``a = exp(-dt / tau)``: the log-odds against
the prior shrink by ``a``, so a contact without confirming looks drifts back to the prior,
one resting on a detection or two within a fraction of ``tau``, a well-confirmed one more
slowly. Forgetting composes exactly (two steps of ``dt1`` and ``dt2`` are one of
``dt1 + dt2``), so it is applied lazily.
"""

from __future__ import annotations

import math

import numpy as np

from marine_sim.params import BeliefParams, SensorParams

__all__ = ["Prior"]

_TINY = 1e-300  # forgetting keeps every hypothesis above this


class Prior:
    """A new contact's prior (:meth:`at`), the search-effort map (:meth:`searched`) and
    forgetting (:meth:`forget`) for one episode's belief."""

    def __init__(self, belief: BeliefParams, sensor: SensorParams, width: float,
                 height: float):
        self.calibrated = belief.model == "calibrated"
        self.tau = belief.decay_s
        self._density = belief.density
        self._map: np.ndarray | None = None
        if self.calibrated and sensor.max_range > 0:
            cell = max(5.0, sensor.r0 / 4.0)
            k = math.ceil(sensor.max_range / cell)
            off = (np.arange(-k, k + 1) * cell)
            r = np.hypot(off[None, :], off[:, None])
            pd = np.where(r <= sensor.max_range,
                          sensor.p_max * np.exp(-(r / sensor.r0) ** 2), 0.0)
            self._cell, self._k, self._kernel = cell, k, 1.0 - pd
            self._map = np.ones((math.ceil(height / cell) + 1, math.ceil(width / cell) + 1))
        p, cs = belief.prior, belief.clutter_share
        self.base = (tuple(self._calibrated_prior(belief.gate, 1.0)) if self.calibrated
                     else (p[0] * (1 - cs), p[0] * cs, p[1], p[2], p[3]))
        """The prior over (empty, clutter, target, mine, object) of an unsearched gate."""
        self._log_base = [math.log(max(v, _TINY)) for v in self.base]
        self._dt = -1.0
        self._pow: tuple[float, list[float]] = (1.0, [1.0] * 5)

    def _calibrated_prior(self, gate: float, undetected: float) -> list[float]:
        a = math.pi * gate * gate * undetected
        q = [rho * a for rho in self._density]
        tot = q[0] + q[1] + q[2] + q[3]
        if tot > 0.5:  # a gate as large as the spacing of things: keep half for "empty"
            q = [v * 0.5 / tot for v in q]
            tot = 0.5
        return [1.0 - tot, q[0], q[1], q[2], q[3]]

    def at(self, gate: float, x: float, y: float) -> list[float]:
        """The prior of a new contact at ``(x, y)`` whose detection had gate ``gate``."""
        if not self.calibrated:
            return list(self.base)
        return self._calibrated_prior(gate, self.undetected(x, y))

    def undetected(self, x: float, y: float) -> float:
        """The search-effort map at ``(x, y)``: the share of things there that every look so
        far would have missed (1 without a map)."""
        m = self._map
        if m is None:
            return 1.0
        i = min(m.shape[1] - 1, max(0, int(x // self._cell)))
        j = min(m.shape[0] - 1, max(0, int(y // self._cell)))
        return float(m[j, i])

    def searched(self, x: float, y: float) -> None:
        """A look from ``(x, y)``: the map's cells in range keep ``1 - p_d(r)`` of their
        share."""
        m = self._map
        if m is None:
            return
        k, (ny, nx) = self._k, m.shape
        i, j = int(x // self._cell), int(y // self._cell)
        x0, x1, y0, y1 = max(0, i - k), min(nx, i + k + 1), max(0, j - k), min(ny, j + k + 1)
        if x0 >= x1 or y0 >= y1:
            return
        m[y0:y1, x0:x1] *= self._kernel[y0 - j + k:y1 - j + k, x0 - i + k:x1 - i + k]

    def forget(self, p: list[float], dt: float) -> list[float]:
        """``p`` predicted ``dt`` seconds forward (forgetting towards :attr:`base`)."""
        if dt != self._dt:
            a = math.exp(-dt / self.tau)
            self._dt = dt
            self._pow = (a, [math.exp((1.0 - a) * q) for q in self._log_base])
        a, w = self._pow
        new = [(v if v > _TINY else _TINY) ** a * q for v, q in zip(p, w, strict=True)]
        tot = new[0] + new[1] + new[2] + new[3] + new[4]
        return [v / tot for v in new]
