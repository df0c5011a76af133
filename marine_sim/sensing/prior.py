"""The belief's prior for a new contact, and forgetting towards it (``belief.model``,
``belief.decay_s``); the Bayes update itself is in :mod:`marine_sim.sensing.contacts`.

**fixed** (the default): every new contact starts from ``belief.prior``, its ``nothing``
split into clutter and empty by ``clutter_share``.

**calibrated**: a new contact starts from the chance that a thing of each kind, not yet
detected, lies in the detection's gate disc of radius ``g``:
``P(k) = rho_k * u(x) * pi * g^2``, with ``rho_k`` the scenario's expected count of kind
``k`` per m^2 of the area the entities are placed in (clutter included) and ``u(x)`` the
share of things at the detection's spot ``x`` that every earlier look would have missed (the
search-effort map): ``u(x) = prod_v (1 - p_d(|x - v|))`` over the positions ``v`` of the
earlier looks within ``max_range`` of ``x`` (1 where nothing has looked yet; the looks are
kept in buckets of ``max_range``, so this is exact at little cost); with the side-scan
(``sensor.model: side_scan``) the product is over the earlier pings' strips that hold ``x``
(:class:`marine_sim.sensing.swath.Strip`, kept in buckets), ``p_d`` the side-scan's at the ground
range they crossed it at (one factor per strip: a straight pass counts once; repeated
passes from the same aspect are taken as independent here). ``P(empty)`` is the rest. The
false-alarm likelihood ``q_fa`` of the update is over the same disc, so the posterior after
one detection is the share of such detections that the scenario's undetected entities and its
false alarms produce.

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
from typing import Any, Final

import numpy as np
from mypy_extensions import mypyc_attr

from marine_sim.dynamics.jit import COMPILED
from marine_sim.map import pointsets
from marine_sim.params import BeliefParams, SensorParams
from marine_sim.sensing.swath import Strip

__all__ = ["Prior"]

_TINY: Final = 1e-300  # forgetting keeps every hypothesis above this
_STEPS: Final = 256  # forgetting remembers its factors for this many step lengths


@mypyc_attr(allow_interpreted_subclasses=True)
class Prior:
    """A new contact's prior (:meth:`at`), the search-effort map (:meth:`searched`) and
    forgetting (:meth:`forget`) for one episode's belief."""

    def __init__(self, belief: BeliefParams, sensor: SensorParams, width: float,
                 height: float):
        self.calibrated = belief.model == "calibrated"
        self.tau = belief.decay_s
        self._density = belief.density
        self._looks: list[Any] | None = None
        """The disc's looks, in the order taken: their x, y and bucket column and row (as
        floats), in float64 arrays of room for :attr:`_n_looks` and more (lists of Python
        floats uncompiled: :func:`marine_sim.dynamics.jit.data`)."""
        self._n_looks = 0
        self._strips: dict[tuple[int, int], list[Strip]] | None = None
        self._sensor = sensor
        if self.calibrated and sensor.max_range > 0 and sensor.side_scan:
            self._strips = {}
            self._bucket = sensor.max_range + 20.0  # m: holds a strip up to 20 m long
        elif self.calibrated and sensor.max_range > 0:
            self._looks = _room([], 64)
            self._range = sensor.max_range
            self._inv_r0 = 1.0 / sensor.r0
            self._p_max = sensor.p_max
        p, cs = belief.prior, belief.clutter_share
        self.base = (tuple(self._calibrated_prior(belief.gate, 1.0)) if self.calibrated
                     else (p[0] * (1 - cs), p[0] * cs, p[1], p[2], p[3]))
        """The prior over (empty, clutter, target, mine, object) of an unsearched gate."""
        self._log_base = [math.log(max(v, _TINY)) for v in self.base]
        self._pow: dict[float, tuple[float, float, float, float, float, float]] = {}
        """Per step ``dt`` seen: ``a`` and the prior's weights ``pi_h^(1 - a)``."""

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
        far would have missed (1 without looks)."""
        strips = self._strips
        if strips:
            keep = 1.0
            p_side = self._sensor.p_side
            b = self._bucket
            cx, cy = int(x // b), int(y // b)
            seen: set[int] = set()  # a long strip is in several buckets
            for gx in (cx - 1, cx, cx + 1):
                for gy in (cy - 1, cy, cy + 1):
                    for strip in strips.get((gx, gy), ()):
                        s = strip.offset(x, y)
                        if s == s and id(strip) not in seen:  # in the strip (not NaN)
                            seen.add(id(strip))
                            keep *= 1.0 - p_side(abs(s))
            return keep
        n = self._n_looks
        if not n:
            return 1.0
        r = self._range
        lx, ly, lgx, lgy = self._looks  # type: ignore[misc]
        return pointsets.undetected(lx, ly, lgx, lgy, n, float(int(x // r)),
                                    float(int(y // r)), x, y, r * r,
                                    self._inv_r0 * self._inv_r0, self._p_max, 2.0)

    def searched(self, x: float, y: float) -> None:
        """A look was taken from ``(x, y)``: later priors in its range account for it."""
        looks = self._looks
        if looks is None:
            return
        n = self._n_looks
        if n == len(looks[0]):
            looks = self._looks = _room(looks, 2 * n)
        r = self._range
        lx, ly, lgx, lgy = looks
        lx[n], ly[n], lgx[n], lgy[n] = x, y, float(int(x // r)), float(int(y // r))
        self._n_looks = n + 1

    def swept(self, strip: Strip) -> None:
        """A side-scan ping swept ``strip``: later priors in it account for it (kept in the
        bucket of its ping's position when it reaches no further than a bucket, so that
        :meth:`undetected` finds it in the 3x3 buckets around a point; else in every bucket
        its box touches)."""
        strips = self._strips
        if strips is None:
            return
        b = self._bucket
        if strip.reach <= b:
            key = (int(strip.x1 // b), int(strip.y1 // b))
            bucket = strips.get(key)
            if bucket is None:
                strips[key] = [strip]
            else:
                bucket.append(strip)
            return
        bx0, by0, bx1, by1 = strip.box()
        for gx in range(int(bx0 // b), int(bx1 // b) + 1):
            for gy in range(int(by0 // b), int(by1 // b) + 1):
                strips.setdefault((gx, gy), []).append(strip)

    def forget(self, p: list[float], dt: float) -> list[float]:
        """``p`` predicted ``dt`` seconds forward (forgetting towards :attr:`base`)."""
        f = self._pow.get(dt)
        if f is None:
            f = self._factors(dt)
        a, w0, w1, w2, w3, w4 = f
        v0, v1, v2, v3, v4 = p
        t = _TINY
        n0 = (v0 if v0 > t else t) ** a * w0
        n1 = (v1 if v1 > t else t) ** a * w1
        n2 = (v2 if v2 > t else t) ** a * w2
        n3 = (v3 if v3 > t else t) ** a * w3
        n4 = (v4 if v4 > t else t) ** a * w4
        tot = n0 + n1 + n2 + n3 + n4
        return [n0 / tot, n1 / tot, n2 / tot, n3 / tot, n4 / tot]

    def _factors(self, dt: float) -> tuple[float, float, float, float, float, float]:
        """Forgetting over ``dt``: ``a = exp(-dt / tau)`` and the weights ``pi_h^(1 - a)``
        (remembered per ``dt``: the episode's ticks repeat a few step lengths)."""
        if len(self._pow) >= _STEPS:
            self._pow.clear()
        a = math.exp(-dt / self.tau)
        w = [math.exp((1.0 - a) * q) for q in self._log_base]
        f = self._pow[dt] = (a, w[0], w[1], w[2], w[3], w[4])
        return f


def _room(looks: list[Any], size: int) -> list[Any]:
    """The four columns of :attr:`Prior._looks` grown to room for ``size`` looks."""
    if not looks:
        looks = [np.zeros(0) if COMPILED else [] for _ in range(4)]
    if COMPILED:
        return [np.concatenate([a, np.zeros(size - len(a))]) for a in looks]
    return [a + [0.0] * (size - len(a)) for a in looks]
