"""The sonar's detection model: what one look reports (the all-round disc, ``sensor.model:
disc``; the side-scan's strip is :mod:`marine_sim.sensing.sidescan`'s, which reuses the draws of a
detection's report and of false alarms' count and labels from here).

One *look* per tick, only when fully submerged. The footprint is the disc of radius
``max_range`` around the vehicle; the seabed's entities are found with a bounding-box query
(:meth:`marine_sim.map.entities.Entities.within`), then each entity's exact range ``r`` is
checked.

- Detection: an entity at range ``r <= max_range`` is detected with probability
  ``p_d(r) = p_max * exp(-(r / r0)^2)``, independently per look.
- Classification: a detected entity of kind ``k`` is reported with label ``l`` with
  probability ``confusion[k][l]`` (labels: clutter, target, mine, object); clutter is
  reported as a target, mine or object now and then.
- Position: the reported position is the true one plus Gaussian noise of standard
  deviation ``sigma + sigma_per_m * r`` on each axis.
- False alarms: a Poisson number (mean ``false_alarm_rate``) per look, uniform over the
  footprint, labelled uniformly target, mine or object.

All randomness comes from one ``numpy.random.Generator``, drawn in blocks. What the belief
makes of the detections is :class:`marine_sim.sensing.contacts.Sensor`'s.
"""

from __future__ import annotations

import itertools
import math
from typing import Final

import numpy as np
from mypy_extensions import mypyc_attr

from marine_sim.map.entities import Entities
from marine_sim.params import SensorParams

__all__ = ["Sonar"]

_BLOCK: Final = 4096
_TWO_PI: Final = 2 * math.pi


@mypyc_attr(allow_interpreted_subclasses=True)
class Sonar:
    """A range-limited, misclassifying, false-alarming sonar (:meth:`sample`)."""

    def __init__(self, sensor: SensorParams, rng: np.random.Generator):
        self.params = sensor
        self.rng = rng
        self._u: list[float] = []  # the current block of uniform numbers ...
        self._ui = _BLOCK  # ... and the index of the next one to use
        self._n: list[float] = []  # the same for normal numbers
        self._ni = _BLOCK
        r = sensor.max_range
        self._rmax, self._rmax2 = r, r * r
        self._inv_r0 = 1.0 / sensor.r0
        self._p_max = sensor.p_max
        self._sigma, self._sigma_per_m = sensor.sigma, sensor.sigma_per_m
        self._cum = [list(itertools.accumulate(row)) for row in sensor.confusion]
        self._poisson = _poisson_table(sensor.false_alarm_rate)
        self._cell_size = max(10.0, 0.5 * r)
        self._cx = self._cy = math.nan  # the grid cell and entity version of the candidates
        self._version = 0
        self._cands: tuple[tuple[float, float, int], ...] = ()
        self.false_alarms = 0

    # --- random numbers in blocks ----------------------------------------------------------
    def _uniforms(self) -> list[float]:
        """The next block of uniform numbers (the previous one is used up)."""
        self._u = self.rng.random(_BLOCK).tolist()
        return self._u

    def _uniform(self) -> float:
        """The next uniform number."""
        if self._ui >= _BLOCK:
            self._uniforms()
            self._ui = 0
        self._ui += 1
        return self._u[self._ui - 1]

    def _normals(self) -> list[float]:
        """The next block of standard normal numbers (the previous one is used up)."""
        self._n = self.rng.standard_normal(_BLOCK).tolist()
        return self._n

    # --- one look ------------------------------------------------------------------------------
    def sample(self, x: float, y: float,
               entities: Entities) -> list[tuple[float, float, int, int]]:
        """Draw one look's detections ``(x, y, label, kind)`` (kind -1: false alarm).

        Broad phase: the entities in the water whose circles touch the vehicle's grid cell
        grown by the range (:meth:`Entities.within`: a bounding-box query of the seabed),
        redone when the vehicle changes cell or an entity is lifted; narrow phase: the exact
        range of each candidate. Per candidate in range one uniform number (detected?), and
        for a detection two normal ones (the position) and a uniform one (the label); then one
        uniform number for the count of false alarms and three per false alarm. The blocks
        of numbers are read in place (an index into each), each refilled from the generator
        at the draw that finds it used up, so the generator is called in the same order as
        by a draw-at-a-time sampler.
        """
        rmax = self._rmax
        dets: list[tuple[float, float, int, int]] = []
        if rmax <= 0.0:
            return dets
        cell = self._cell_size
        cx, cy = x // cell, y // cell  # whole numbers, as floats
        if cx != self._cx or cy != self._cy or entities.version != self._version:
            self._cx, self._cy, self._version = cx, cy, entities.version
            x0, y0 = cx * cell - rmax, cy * cell - rmax
            self._cands = entities.within(x0, y0, x0 + cell + 2 * rmax, y0 + cell + 2 * rmax)
        u, i = self._u, self._ui
        rmax2, pmax, inv_r0 = self._rmax2, self._p_max, self._inv_r0
        for ex, ey, kind in self._cands:
            dx, dy = ex - x, ey - y
            r2 = dx * dx + dy * dy
            if r2 > rmax2:
                continue
            if i >= _BLOCK:
                u, i = self._uniforms(), 0
            i += 1
            if u[i - 1] < pmax * math.exp(-r2 * inv_r0 * inv_r0):
                self._ui = i
                dets.append(self.report(ex, ey, kind, math.sqrt(r2)))
                u, i = self._u, self._ui
        poisson = self._poisson
        if poisson:
            if i >= _BLOCK:
                u, i = self._uniforms(), 0
            v = u[i]
            i += 1
            if v > poisson[0]:  # false alarms (rare): drawn one number at a time
                self._ui = i
                k = self._false_count(v)
                for _ in range(k):
                    r = rmax * math.sqrt(self._uniform())
                    a = _TWO_PI * self._uniform()
                    dets.append((x + r * math.cos(a), y + r * math.sin(a), self.false_label(),
                                 -1))
                self.false_alarms += k
                return dets
        self._ui = i
        return dets

    def report(self, ex: float, ey: float, kind: int, r: float) -> tuple[float, float, int, int]:
        """The detection ``(x, y, label, kind)`` of an entity of ``kind`` at ``(ex, ey)``,
        range ``r``: two normal numbers (the position noise, ``sigma + sigma_per_m * r``
        per axis), then a uniform one (the label, by the confusion row of ``kind``)."""
        s = self._sigma + self._sigma_per_m * r
        n, j = self._n, self._ni
        if j >= _BLOCK:
            n, j = self._normals(), 0
        px = ex + s * n[j]
        j += 1
        if j >= _BLOCK:
            n, j = self._normals(), 0
        py = ey + s * n[j]
        self._ni = j + 1
        v = self._uniform()
        cum = self._cum[kind]
        label = 0 if v < cum[0] else 1 if v < cum[1] else 2 if v < cum[2] else 3
        return (px, py, label, kind)

    def _false_count(self, v: float) -> int:
        """The number of false alarms of a look whose uniform number ``v`` exceeds
        P(N = 0)."""
        poisson = self._poisson
        k = 1
        while k < len(poisson) and v > poisson[k]:
            k += 1
        return k

    def false_label(self) -> int:
        """A false alarm's label: target, mine or object, equally likely (one uniform)."""
        return 1 + min(2, int(3 * self._uniform()))


def _poisson_table(lam: float) -> list[float]:
    """Cumulative Poisson probabilities P(N <= n), up to where they reach ~1."""
    if lam <= 0.0:
        return []
    out: list[float] = []
    term = math.exp(-lam)
    total = 0.0
    n = 0
    while total < 1.0 - 1e-12 and n < lam + 20 * math.sqrt(lam) + 30:
        total += term
        out.append(total)
        n += 1
        term *= lam / n
    return out
