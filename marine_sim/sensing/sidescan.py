"""The side-scan sensor (``sensor.model: side_scan``): one ping per tick, correlated looks.

**Pinging.** Every tick the vehicle is fully submerged the sonar pings, reading the
vehicle's heading (:meth:`~marine_sim.dynamics.vehicle.Vehicle.heading_vector`: the beams are
across the hull, so a crabbing vehicle's strip is skewed). A ping's footprint is the
:class:`~marine_sim.sensing.swath.Strip` swept since the previous ping (the previous tick's), so
consecutive pings tile the seabed; it is looked at only when the *ground* speed over it
(the distance between the pings over the time between them) is in the survey band
``[speed_min, speed_max]``: the seabed is imaged along the track over ground (the spacing
of the pings on the seabed is ground speed times the ping interval, whatever the water
does), and the band stands for the speeds at which the image holds (too slow: the vehicle
hovers and yaws, smearing it; too fast: too few pings on a small thing). After a tick
without a ping (at the surface or diving) the first ping only starts the chain again.

**Detection.** An entity in the strip at ground range ``r`` is detected with probability
:meth:`~marine_sim.params.SensorParams.p_side` (a range term times a grazing-angle term);
classification and position noise (``sigma + sigma_per_m * r``) are the disc's; false
alarms are a Poisson number (mean ``false_alarm_rate``) per ping, uniform over the strip.

**Correlated looks.** Looks of a spot from the same geometry see the same highlight and
shadow, so they are not independent. A contact takes a new *independent observation* only
when its *aspect* (the beam's direction from the track to it: the heading turned 90 degrees
to its side) has turned by at least ``aspect_deg``, or its ground range changed by at least
``range_step`` m, since its last independent observation (a new contact's first detection
is one). An independent observation is a Bayes update (the disc's likelihoods, ``p_d`` the
side-scan's): *detected* or *not detected*. Within one pass (no new observation):

- a detection only refines the contact's position (and counts as a hit);
- if the pass's observation was *not detected* (the estimated position fell in an earlier
  strip than the thing's echo), the pass's first detection replaces it: the posterior goes
  back to before the miss and takes the *detected* update instead;
- a miss changes nothing.

So N pings of one spot in one pass move the belief as one look does, and a second pass
from another aspect (the next lane, the other side) moves it again. The chance ``q_fa`` of
a false alarm in a contact's gate is that of one pass: ``false_alarm_rate * pi g^2 /
area`` with ``area`` the strip's (:attr:`~marine_sim.sensing.swath.Strip.area`).
"""

from __future__ import annotations

import math

import numpy as np
from mypy_extensions import mypyc_attr

from marine_sim.dynamics.vehicle import Vehicle
from marine_sim.map.entities import Entities
from marine_sim.params import BeliefParams, MarineParams, SensorParams
from marine_sim.sensing.contacts import MINE_H, OBJECT_H, TARGET_H, Contact, Sensor, missed
from marine_sim.sensing.swath import Strip

__all__ = ["SideScanSensor", "make_sensor"]


@mypyc_attr(allow_interpreted_subclasses=True)
class SideScanSensor(Sensor):
    """A side-scan sonar on ``vehicle`` whose pings update a belief with correlated looks."""

    def __init__(self, sensor: SensorParams, belief: BeliefParams, rng: np.random.Generator,
                 area: tuple[float, float], vehicle: Vehicle, tick_period: float):
        super().__init__(sensor, belief, rng, area)
        self.vehicle = vehicle
        self._tick = tick_period
        lo, hi = sensor.speed_min, sensor.speed_max
        self._band2 = (lo * lo, hi * hi)
        self._gap = sensor.nadir_gap
        self._cos_aspect = math.cos(math.radians(sensor.aspect_deg))
        self._range_step = sensor.range_step
        self._lam_pi = math.pi * sensor.false_alarm_rate
        self._p_side = sensor.p_side
        r = self._rmax
        self._allow = self._cell_size
        """m: strips up to this long use the per-cell pools (longer: direct queries)."""
        self._grow = r + self._allow  # the entity pool's reach beyond the vehicle's cell
        self._gate_max = max(belief.gate, 3 * (sensor.sigma + sensor.sigma_per_m * r))
        self._reach(r + self._allow + self._gate_max)
        self._ping: tuple[float, float, float, float, float] | None = None
        """The last ping's ``(x, y, cos heading, sin heading, time)`` (None: the chain is
        broken)."""
        self.strip: Strip | None = None
        """The last ping's footprint (None: that tick did not look)."""

    def look(self, x: float, y: float, entities: Entities, now: float = 0.0,
             offset: tuple[float, float] | None = None) -> bool:
        """Ping from ``(x, y)`` at ``now`` and, if the ground speed since the last ping is in
        the survey band, update the belief with the strip swept since; True when any
        contact's flags changed.

        ``offset`` (:mod:`marine_sim.dynamics.navigation`): the position estimate less the truth.
        The strip is swept by the true track and the seabed sampled over it; the detections and
        the strip the belief is updated over are where the vehicle believes them, shifted by
        ``offset`` (as :meth:`marine_sim.sensing.contacts.Sensor.look` does for the disc)."""
        hx, hy = self.vehicle.heading_vector()
        last = self._ping
        self._ping = (x, y, hx, hy, now)
        self.strip = None
        self.last_detections = []
        if last is None or self._rmax <= 0.0:
            return False
        dt = now - last[4]
        if not 0.0 < dt <= 1.5 * self._tick:  # the chain broke: this ping starts a new one
            return False
        dx, dy = x - last[0], y - last[1]
        v2 = (dx * dx + dy * dy) / (dt * dt)
        lo2, hi2 = self._band2
        if not lo2 <= v2 <= hi2:
            return False
        strip = self.strip = Strip(last[0], last[1], last[2], last[3], x, y, hx, hy,
                                   self._gap, self._rmax)
        self.looks += 1
        dets = self.sample_strip(strip, entities)
        self.look_offset = offset
        if offset is not None:
            ox, oy = offset
            dets = [(px + ox, py + oy, label, kind) for px, py, label, kind in dets]
            strip = Strip(last[0] + ox, last[1] + oy, last[2], last[3], x + ox, y + oy, hx, hy,
                          self._gap, self._rmax)
        self.last_detections = dets
        self.detections += len(dets)
        return self.update_strip(strip, dets, now)

    # --- the sonar ----------------------------------------------------------------------------
    def sample_strip(self, strip: Strip,
                     entities: Entities) -> list[tuple[float, float, int, int]]:
        """Draw one ping's detections ``(x, y, label, kind)`` (kind -1: false alarm).

        Broad phase: the entities whose circles touch the vehicle's grid cell grown by the
        range and the longest strip of the pools (:meth:`Entities.within`, redone when the
        vehicle changes cell or an entity is lifted; a longer strip queries its own box);
        narrow phase: :meth:`Strip.offset`. Per entity in the strip one uniform number
        (detected?), for a detection two normal ones and a uniform one (:meth:`report`);
        then one uniform number for the count of false alarms and three per false alarm
        (along, across, label)."""
        x, y = strip.x1, strip.y1
        if strip.length <= self._allow:
            cell = self._cell_size
            cx, cy = x // cell, y // cell
            if cx != self._cx or cy != self._cy or entities.version != self._version:
                self._cx, self._cy, self._version = cx, cy, entities.version
                grow = self._grow
                x0, y0 = cx * cell - grow, cy * cell - grow
                self._cands = entities.within(x0, y0, x0 + cell + 2 * grow,
                                              y0 + cell + 2 * grow)
            cands = self._cands
        else:
            cands = entities.within(*strip.box())
        offset, p_side, uniform = strip.offset, self._p_side, self._uniform
        dets: list[tuple[float, float, int, int]] = []
        for ex, ey, kind in cands:
            s = offset(ex, ey)
            if s != s:  # NaN: not in the strip
                continue
            r = s if s >= 0.0 else -s
            if uniform() < p_side(r):
                dets.append(self.report(ex, ey, kind, r))
        poisson = self._poisson
        if poisson:
            v = uniform()
            if v > poisson[0]:
                k = self._false_count(v)
                gap, width = self._gap, self._rmax - self._gap
                for _ in range(k):
                    t = uniform()
                    w = 2.0 * uniform() - 1.0
                    s = gap + width * abs(w)
                    px, py = strip.point(t, s if w >= 0.0 else -s)
                    dets.append((px, py, self.false_label(), -1))
                self.false_alarms += k
        return dets

    # --- the belief ---------------------------------------------------------------------------
    def _det_range(self, px: float, py: float, x: float, y: float) -> float:
        strip = self.strip
        return abs(strip.across(px, py)) if strip is not None else math.hypot(px - x, py - y)

    def _pd(self, r: float) -> float:
        """``p_d`` at ground range ``r`` clamped into the swath (a contact's estimate may lie
        just outside it)."""
        if r <= self._gap:
            r = math.nextafter(self._gap, math.inf)
        elif r > self._rmax:
            r = self._rmax
        return self._p_side(r)

    def _fresh(self, c: Contact, s: float, strip: Strip) -> bool:
        """Whether a look of ``c`` at signed ground range ``s`` across ``strip`` is a new
        independent observation (aspect turned by ``aspect_deg`` or range changed by
        ``range_step`` since the last); if so it is noted as ``c``'s last."""
        hx, hy = strip.h1
        ax, ay = (-hy, hx) if s >= 0.0 else (hy, -hx)  # the beam's direction to c
        r = s if s >= 0.0 else -s
        if (c.obs_r >= 0.0 and ax * c.obs_ax + ay * c.obs_ay > self._cos_aspect
                and abs(r - c.obs_r) < self._range_step):
            return False
        c.obs_ax, c.obs_ay, c.obs_r = ax, ay, r
        return True

    def _observe(self, c: Contact, x: float, y: float) -> float:
        strip = self.strip
        if strip is None:
            return super()._observe(c, x, y)
        s = strip.across(c.x, c.y)
        if self._fresh(c, s, strip):
            c.obs_p = None
        elif c.obs_p is not None:  # the pass's miss: replaced by this detection
            c.p, c.obs_p = c.obs_p, None
        else:
            return -1.0
        return self._pd(abs(s))

    def update_strip(self, strip: Strip, dets: list[tuple[float, float, int, int]],
                     now: float = 0.0) -> bool:
        """Bayes-update the contacts with one ping's detections over ``strip`` at ``now``
        (the correlated-look rules of the module docstring); True when a contact's flags
        changed, it appeared with flags or was forgotten with flags."""
        x, y = strip.x1, strip.y1
        area = strip.area
        self._fa_density = self._lam_pi / area if area > 0.0 else math.inf
        if strip.length <= self._allow:
            reach2 = self._reach2
            near = [c for c in self._pool_at(x, y)
                    if (dx := c.x - x) * dx + (dy := c.y - y) * dy <= reach2]
        else:
            g = self._gate_max
            bx0, by0, bx1, by1 = strip.box()
            near = [c for c in self.contacts
                    if bx0 - g <= c.x <= bx1 + g and by0 - g <= c.y <= by1 + g]
        changed = self._associate(x, y, dets, near, now) if dets else False
        self.prior.swept(strip)
        look, forget, offset = self.looks, self.forget, strip.offset
        sigma, sigma_per_m, gate0 = self._sigma, self._sigma_per_m, self.belief.gate
        fa_density, drop, threshold = self._fa_density, self.belief.drop, self._min_threshold
        dropping = False
        for c in near:
            if c.last == look or c.done:
                continue
            s = offset(c.x, c.y)
            if s != s or not self._fresh(c, s, strip):
                continue
            if now > c.seen:
                forget(c, now)
            r = s if s >= 0.0 else -s
            g = 3.0 * (sigma + sigma_per_m * r)
            if g < gate0:
                g = gate0
            before = list(c.p)
            if not missed(c.p, 1.0 - self._pd(r), fa_density * g * g):
                continue
            c.obs_p = before
            p = c.p
            if c.flags or p[TARGET_H] + p[MINE_H] + p[OBJECT_H] >= threshold:
                changed |= self.classify(c)
            if p[0] >= drop:
                dropping = True
        if dropping:
            changed |= self._drop()
        return changed


def make_sensor(params: MarineParams, rng: np.random.Generator, vehicle: Vehicle) -> Sensor:
    """The episode's sonar and belief: a :class:`SideScanSensor` under ``sensor.model:
    side_scan``, else the disc's :class:`~marine_sim.sensing.contacts.Sensor`."""
    area = (params.width, params.height)
    if params.sensor.side_scan:
        return SideScanSensor(params.sensor, params.belief, rng, area, vehicle,
                              params.tick_period_s)
    return Sensor(params.sensor, params.belief, rng, area)
