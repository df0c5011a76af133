"""The sonar model and the Bayesian belief over contacts.

**Sensor** (one *look* per tick, only when fully submerged). The footprint is the disc of
radius ``max_range`` around the vehicle; the space is queried with a bounding-box query
masked to the entity categories, then each entity's exact range ``r`` is checked.

- Detection: an entity at range ``r <= max_range`` is detected with probability
  ``p_d(r) = p_max * exp(-(r / r0)^2)``, independently per look.
- Classification: a detected entity of kind ``k`` is reported with label ``l`` with
  probability ``confusion[k][l]`` (labels: clutter, target, mine, object); clutter is
  reported as a target, mine or object now and then.
- Position: the reported position is the true one plus Gaussian noise of standard
  deviation ``sigma + sigma_per_m * r`` on each axis.
- False alarms: a Poisson number (mean ``false_alarm_rate``) per look, uniform over the
  footprint, labelled uniformly target, mine or object.

**Belief**. Each contact keeps a posterior over five hypotheses: *empty* (nothing there: its
detections were false alarms), *clutter*, *target*, *mine*, *object*; the belief's
``nothing`` is empty + clutter. A detection is associated with the nearest contact within
the gate ``max(gate, 3 sigma(r))`` that has no detection yet in this look; otherwise it
starts a new contact from the prior. The likelihoods of one look at a contact at range ``r``:

==========  ============================  ====================
hypothesis  detected with label ``l``      not detected
==========  ============================  ====================
empty       ``q_fa * 1/3`` (l != clutter)  ``1 - q_fa``
kind ``k``  ``p_d(r) * confusion[k][l]``   ``1 - p_d(r)``
==========  ============================  ====================

with ``q_fa`` the chance that a false alarm falls in the contact's gate. Every contact in
the footprint without a detection gets the *not detected* update, so a look that sees
nothing lowers the belief that something is there. Contacts whose P(empty) reaches
``belief.drop`` are forgotten; handled contacts (reported, disarmed, picked up) are kept
(they absorb later detections of the same thing) but no longer updated.

The prior a new contact starts from, the search-effort map and forgetting between looks
(``belief.model``, ``belief.decay_s``) are :class:`marine_sim.belief.Prior`'s.

All randomness comes from one ``numpy.random.Generator``, drawn in blocks.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pymunk

from marine_sim.belief import Prior
from marine_sim.entities import ENTITY_MASK, Entities
from marine_sim.params import BeliefParams, SensorParams

EMPTY, CLUTTER_H, TARGET_H, MINE_H, OBJECT_H = range(5)
"""Hypothesis indices of a contact's posterior ``p``."""
FOUND_TARGET, FOUND_MINE, FOUND_OBJECT, LIKELY = 1, 2, 4, 8
"""Bits of :attr:`Contact.flags`: which thresholds its posterior passes."""
_BLOCK = 4096
_FILTER = pymunk.ShapeFilter(mask=ENTITY_MASK)


class Contact:
    """A believed thing at an estimated position."""

    __slots__ = ("armed", "done", "flags", "hits", "id", "inspected", "last", "p", "seen", "w",
                 "x", "y")

    def __init__(self, cid: int, x: float, y: float, w: float, p: list[float]):
        self.id = cid
        self.x, self.y, self.w = x, y, w
        self.p = p
        self.done = False  # handled: reported / disarmed / picked up (or found empty there)
        self.inspected = False  # looked at closely by go_to_likely_target
        self.last = -1  # the look it was last associated in
        self.hits = 1
        self.flags = 0  # FOUND_TARGET | FOUND_MINE | FOUND_OBJECT | LIKELY, as last classified
        self.seen = 0.0  # the time its belief was last updated (forgetting starts there)
        self.armed: bool | None = None  # a believed mine's arming, once inspected

    @property
    def nothing(self) -> float:
        return self.p[EMPTY] + self.p[CLUTTER_H]

    def probabilities(self) -> tuple[float, float, float, float]:
        """Over (nothing, target, mine, object)."""
        p = self.p
        return (p[EMPTY] + p[CLUTTER_H], p[TARGET_H], p[MINE_H], p[OBJECT_H])

    def __repr__(self) -> str:
        probs = ", ".join(f"{v:.3f}" for v in self.probabilities())
        return f"Contact({self.id}, x={self.x:.1f}, y={self.y:.1f}, p=({probs}), done={self.done})"


class Sensor:
    """A range-limited, misclassifying, false-alarming sonar that updates a belief."""

    def __init__(self, sensor: SensorParams, belief: BeliefParams, rng: np.random.Generator,
                 area: tuple[float, float] = (600.0, 600.0)):
        self.params = sensor
        self.belief = belief
        self.rng = rng
        self._u: list[float] = []
        self._ui = 0
        self._n: list[float] = []
        self._ni = 0
        self._cum = [list(np.cumsum(row)) for row in sensor.confusion]
        lam = sensor.false_alarm_rate
        self._poisson = _poisson_table(lam)
        r = sensor.max_range
        # chance that a false alarm lands within a gate of radius g: lam * g^2 / R^2
        self._fa_density = lam / (r * r) if r * r > 0 else 0.0
        self.prior = Prior(belief, sensor, area[0], area[1])
        self._tau = belief.decay_s
        self._flagged: dict[Contact, None] = {}  # contacts with flags, in the order flagged
        self._cell_size = max(10.0, 0.5 * r)
        self._reach = r + max(belief.gate, 3 * (sensor.sigma + sensor.sigma_per_m * r))
        self._min_threshold = min(belief.likely, belief.found)
        self._cell_key: tuple[int, int, int] | None = None
        self._cands: list[tuple[float, float, int]] = []
        self.contacts: list[Contact] = []
        self.looks = 0
        self.detections = 0
        self.false_alarms = 0
        self._next_id = 0
        self.last_detections: list[tuple[float, float, int, int]] = []
        """The last look's detections: ``(x, y, label, kind)``, kind -1 for a false alarm."""
        self.bb_query: Callable[[pymunk.Space, pymunk.BB, pymunk.ShapeFilter],
                                list[pymunk.Shape]] = pymunk.Space.bb_query
        """The sensor's only pymunk call, ``bb_query(space, bb, filter)`` (the unbound
        ``Space.bb_query``): an attribute so that profiling can record the queries
        (:mod:`marine_sim.pymunk_calls`) without slowing the plain path."""

    # --- random numbers in blocks -----------------------------------------------------------
    def _uniform(self) -> float:
        if self._ui >= len(self._u):
            self._u = self.rng.random(_BLOCK).tolist()
            self._ui = 0
        u = self._u[self._ui]
        self._ui += 1
        return u

    def _normal(self) -> float:
        if self._ni >= len(self._n):
            self._n = self.rng.standard_normal(_BLOCK).tolist()
            self._ni = 0
        z = self._n[self._ni]
        self._ni += 1
        return z

    def _label(self, kind: int) -> int:
        u = self._uniform()
        cum = self._cum[kind]
        for label in range(3):
            if u < cum[label]:
                return label
        return 3

    # --- one look ------------------------------------------------------------------------------
    def sample(self, space: pymunk.Space, x: float, y: float,
               entities: Entities) -> list[tuple[float, float, int, int]]:
        """Draw one look's detections ``(x, y, label, kind)`` (kind -1: false alarm).

        Broad phase: a pymunk bounding-box query (masked to the entity categories) over the
        vehicle's grid cell grown by the range, redone when the vehicle changes cell or an
        entity leaves the space; narrow phase: the exact range of each candidate.
        """
        sp = self.params
        rmax = sp.max_range
        dets: list[tuple[float, float, int, int]] = []
        if rmax <= 0.0:
            return dets
        cell_size = self._cell_size
        key = (int(x // cell_size), int(y // cell_size), entities.version)
        if key != self._cell_key:
            self._cell_key = key
            x0, y0 = key[0] * cell_size - rmax, key[1] * cell_size - rmax
            bb = pymunk.BB(x0, y0, x0 + cell_size + 2 * rmax, y0 + cell_size + 2 * rmax)
            index, exs, eys, kinds = entities.index, entities.xs, entities.ys, entities.kinds
            found = sorted(index[shape] for shape in self.bb_query(space, bb, _FILTER))
            self._cands = [(exs[i], eys[i], kinds[i]) for i in found]
        rmax2 = rmax * rmax
        inv_r0 = 1.0 / sp.r0
        pmax = sp.p_max
        for ex, ey, kind in self._cands:
            dx, dy = ex - x, ey - y
            r2 = dx * dx + dy * dy
            if r2 > rmax2:
                continue
            if self._uniform() < pmax * math.exp(-r2 * inv_r0 * inv_r0):
                s = sp.sigma + sp.sigma_per_m * math.sqrt(r2)
                dets.append((ex + s * self._normal(), ey + s * self._normal(),
                             self._label(kind), kind))
        if self._poisson:
            u = self._uniform()
            if u > self._poisson[0]:
                n = 1
                while n < len(self._poisson) and u > self._poisson[n]:
                    n += 1
                for _ in range(n):
                    r = rmax * math.sqrt(self._uniform())
                    a = 2 * math.pi * self._uniform()
                    label = 1 + min(2, int(3 * self._uniform()))
                    dets.append((x + r * math.cos(a), y + r * math.sin(a), label, -1))
                self.false_alarms += n
        return dets

    def look(self, space: pymunk.Space, x: float, y: float, entities: Entities,
             now: float = 0.0) -> bool:
        """Sense once from ``(x, y)`` at time ``now`` and update the belief; True when any
        contact changed."""
        self.looks += 1
        dets = self.sample(space, x, y, entities)
        self.last_detections = dets
        self.detections += len(dets)
        return self.update(x, y, dets, now)

    # --- forgetting ---------------------------------------------------------------------------
    def forget(self, c: Contact, now: float) -> None:
        """Predict ``c``'s belief forward to ``now`` (forgetting towards the prior)."""
        dt = now - c.seen
        if dt > 0.0 and self._tau:
            c.seen = now
            c.p = self.prior.forget(c.p, dt)

    def age(self, now: float) -> bool:
        """Forget up to ``now`` in every flagged, unhandled contact; True when flags changed."""
        if not self._tau or not self._flagged:
            return False
        changed = False
        for c in list(self._flagged):
            if c.done:
                del self._flagged[c]
            elif c.seen < now:
                self.forget(c, now)
                changed |= self.classify(c)
        return changed

    def update(self, x: float, y: float, dets: list[tuple[float, float, int, int]],
               now: float = 0.0) -> bool:
        """Bayes-update the contacts with one look's detections from ``(x, y)`` at ``now``.

        Returns True when a contact crossed a belief threshold (its :attr:`Contact.flags`
        changed), appeared with flags or was forgotten with flags.
        """
        sp, bp = self.params, self.belief
        rmax = sp.max_range
        if rmax <= 0.0:
            return False
        look = self.looks
        reach = self._reach
        reach2 = reach * reach
        near = []
        for c in self.contacts:
            dx, dy = c.x - x, c.y - y
            if dx * dx + dy * dy <= reach2:
                near.append(c)
        if not near and not dets:
            self.prior.searched(x, y)
            return False
        changed = self._associate(x, y, dets, near, now) if dets else False
        self.prior.searched(x, y)
        inv_r0, pmax = 1.0 / sp.r0, sp.p_max
        sigma, sigma_per_m, gate0, fa_density = sp.sigma, sp.sigma_per_m, bp.gate, self._fa_density
        rmax2 = rmax * rmax
        drop = bp.drop
        tau, forget = self._tau, self.prior.forget
        dropping = False
        for c in near:
            if c.last == look or c.done:
                continue
            dx, dy = c.x - x, c.y - y
            r2 = dx * dx + dy * dy
            if r2 > rmax2:
                continue
            if tau and now > c.seen:
                c.p = forget(c.p, now - c.seen)
                c.seen = now
            miss = 1.0 - pmax * math.exp(-r2 * inv_r0 * inv_r0)
            p = c.p
            g = 3.0 * (sigma + sigma_per_m * math.sqrt(r2))
            if g < gate0:
                g = gate0
            q = fa_density * g * g
            e = p[EMPTY] * (1.0 - q) if q < 1.0 else 0.0
            tot = e + (1.0 - p[EMPTY]) * miss
            if tot <= 0.0:
                continue
            k = miss / tot
            p[EMPTY] = e / tot
            p[CLUTTER_H] *= k
            p[TARGET_H] *= k
            p[MINE_H] *= k
            p[OBJECT_H] *= k
            if c.flags or p[TARGET_H] + p[MINE_H] + p[OBJECT_H] >= self._min_threshold:
                changed |= self.classify(c)
            if p[EMPTY] >= drop:
                dropping = True
        if dropping:
            keep = []
            for c in self.contacts:
                if c.done or c.p[EMPTY] < drop:
                    keep.append(c)
                elif c.flags:
                    changed = True
                    self._flagged.pop(c, None)
            self.contacts = keep
        return changed

    def _associate(self, x: float, y: float, dets: list[tuple[float, float, int, int]],
                   near: list[Contact], now: float) -> bool:
        """Give each detection to the nearest free contact in its gate (or a new one)."""
        sp, bp = self.params, self.belief
        look = self.looks
        changed = False
        for dx, dy, label, _kind in dets:
            r = math.hypot(dx - x, dy - y)
            s = sp.sigma + sp.sigma_per_m * r
            gate = max(bp.gate, 3 * s)
            best, best_d2 = None, gate * gate
            for c in near:
                if c.last != look:
                    ex, ey = c.x - dx, c.y - dy
                    d2 = ex * ex + ey * ey
                    if d2 <= best_d2:
                        best, best_d2 = c, d2
            w = 1.0 / (s * s) if s > 0 else 1e12
            if best is None:
                best = self.new_contact(dx, dy, w, self.prior.at(gate, dx, dy))
                best.seen = now
                near.append(best)
            else:
                if not best.done:
                    self.forget(best, now)
                best.hits += 1
                tot = best.w + w
                best.x = (best.x * best.w + dx * w) / tot
                best.y = (best.y * best.w + dy * w) / tot
                best.w = tot
            best.last = look
            if not best.done:
                self._detected(best, x, y, label, gate)
                changed |= self.classify(best)
        return changed

    def new_contact(self, x: float, y: float, w: float, p: list[float]) -> Contact:
        """Start a contact at ``(x, y)`` (position weight ``w``, posterior ``p`` over the
        hypotheses), with the next id, and add it to :attr:`contacts`; its flags stay 0
        until :meth:`classify`."""
        c = Contact(self._next_id, x, y, w, p)
        self._next_id += 1
        self.contacts.append(c)
        return c

    def classify(self, c: Contact) -> bool:
        """Recompute ``c.flags`` from its posterior; True when they changed."""
        p = c.p
        found = self.belief.found
        flags = 0
        if p[TARGET_H] >= found:
            flags |= FOUND_TARGET
        if p[MINE_H] >= found:
            flags |= FOUND_MINE
        if p[OBJECT_H] >= found:
            flags |= FOUND_OBJECT
        if not flags and p[TARGET_H] + p[MINE_H] + p[OBJECT_H] >= self.belief.likely:
            flags |= LIKELY
        if flags != c.flags:
            c.flags = flags
            if flags:
                self._flagged[c] = None
            else:
                self._flagged.pop(c, None)
            return True
        return False

    def _detected(self, c: Contact, x: float, y: float, label: int, gate: float) -> None:
        sp = self.params
        q = math.hypot(c.x - x, c.y - y) / sp.r0
        pd = sp.p_max * math.exp(-q * q)
        conf = sp.confusion
        p = c.p
        qfa = min(1.0, self._fa_density * gate * gate) / 3.0 if label else 0.0
        new = (p[EMPTY] * qfa, p[CLUTTER_H] * pd * conf[3][label],
               p[TARGET_H] * pd * conf[0][label], p[MINE_H] * pd * conf[1][label],
               p[OBJECT_H] * pd * conf[2][label])
        tot = new[0] + new[1] + new[2] + new[3] + new[4]
        if tot > 0.0:
            c.p = [v / tot for v in new]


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
