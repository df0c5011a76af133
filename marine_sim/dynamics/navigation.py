"""Dead reckoning with GPS fixes at the surface (``navigation.model: dead_reckoning``).

Under ``model: exact`` (the default) the vehicle knows its true position and none of this
runs. Under ``dead_reckoning`` the vehicle navigates by an *estimate* of its position whose
error ``e = estimate - truth`` (:class:`DeadReckoning`) is advanced once per tick, at the
start of :meth:`marine_sim.world.World.sense`, over the ``dt`` since the last tick:

- *drift* (submerged, diving, surfacing, and at the surface before a fix): the dead
  reckoning integrates the vehicle's velocity through the water plus a current model that
  misses the fraction ``m = unmodelled_current`` of the current ``c`` acting on the vehicle
  (at its true position and depth), so the estimate moves at ``v - m c`` while the truth
  moves at ``v``: ``e += -m c dt + random_walk sqrt(dt) (n_x, n_y)`` with ``n`` standard
  normal (per axis, the random walk alone has variance ``random_walk^2 t``). ``c`` is taken
  at the tick (Euler over the tick period).
- *fix*: at the first tick at which the vehicle has been at the surface
  (:attr:`~marine_sim.dynamics.vehicle.Vehicle.at_surface`, observed at ticks) for ``fix_time_s``,
  the error is reset to GPS noise ``gps_sigma (n_x, n_y)``; it is then held (the receiver tracks)
  until the vehicle leaves the surface. A tree that never surfaces never gets a fix.

**What the vehicle believes about its error** (:attr:`DeadReckoning.uncertainty`, read by
the ``fix_needed`` condition). The vehicle cannot know ``e``; it knows how long it has drifted
since its last fix, its drift rates and the current its model gives at its estimated
position, so it keeps the 1-sigma uncertainty

    u = sqrt(g^2 + q^2 tau + b^2),   b = sum over the drifting ticks of m |c(est)| dt

with ``g = gps_sigma`` after a fix (0 before the first one: the start position is surveyed),
``q = random_walk``, ``tau`` the time drifted since the last fix (the ``dt`` of the drifting
ticks) and ``b`` the unmodelled current's worst-case bias (``|c(est)|`` the current's speed at
the estimated position and the vehicle's depth, so in a uniform current ``b = m |c| tau``).
A fix resets it to ``g``; it is held while the fix is.

The normal numbers come from world seed's navigation stream
(:func:`marine_sim.dynamics.streams.navigation_stream`): two per drifting tick, two per fix.

**What is estimated and what is true.** Estimated (the vehicle's belief): ``World.x, World.y``
and everything the tree and planners read from them (distances to goals, the nearest
contact, roadmap routes, coverage lanes swept and roadmap waypoints visited, the pilot's
waypoint following: :attr:`Vehicle.nav_offset <marine_sim.dynamics.vehicle.Vehicle.nav_offset>`),
and the contacts: a look is taken from the true position but its detections are recorded
shifted by ``e`` and the belief is updated from the estimated position
(:meth:`marine_sim.sensing.contacts.Sensor.look`). True (physics and rewards): the body in pymunk
(motion, current, collisions), the sonar's physics, the comms radio range (``in_comms``,
``report``), the reach of inspecting, disarming and picking up (the entity nearest the true
position), the drop-off (the true position within its radius), and whether a report is
credited (the reported contact's position, in the estimated frame, must lie within
``match_radius`` of a real target). ``World.true_x, World.true_y`` hold the truth.
"""

from __future__ import annotations

import math
from typing import Final, Protocol

import numpy as np
from mypy_extensions import mypyc_attr

from marine_sim.dynamics.current import CurrentField
from marine_sim.dynamics.kernels import nav_drift
from marine_sim.dynamics.streams import Normals
from marine_sim.params import NavigationParams

__all__ = ["DeadReckoning", "Hull", "make_navigation"]


class Hull(Protocol):
    """What the dead reckoning reads of a vehicle (:class:`marine_sim.dynamics.vehicle.Vehicle`):
    whether it is at the surface, its depth and how the current grows towards the surface."""

    @property
    def at_surface(self) -> bool: ...

    depth: float
    surface_factor: float


_EPS: Final = 1e-9


@mypyc_attr(allow_interpreted_subclasses=True)
class DeadReckoning:
    """The error of one episode's position estimate (see the module docstring)."""

    def __init__(self, params: NavigationParams, current: CurrentField,
                 rng: np.random.Generator):
        self.params = params
        self.current = current
        self.normals = Normals(rng)
        self.ex = self.ey = 0.0
        """The error: estimate - truth (m)."""
        self._q = params.random_walk
        self._miss = params.unmodelled_current
        self._t = 0.0  # the time of the last update
        self._surfaced = -1.0  # the first tick time at the surface (-1: not at the surface)
        self.fixed = False
        """Fixed since it last came to the surface."""
        self.fixes = 0
        self._var0 = 0.0  # the error variance at the last fix (0: the surveyed start)
        self._tau = 0.0  # the time drifted since the last fix (s)
        self._bias = 0.0  # the unmodelled current's worst-case bias since the last fix (m)
        self.updates = 0
        self.error_sum = 0.0
        self.error_max = 0.0

    def update(self, t: float, x: float, y: float, vehicle: Hull) -> tuple[float, float]:
        """Advance the error to time ``t`` for ``vehicle`` (truly) at ``(x, y)``; returns it."""
        dt = t - self._t
        self._t = t
        drifts = True
        if vehicle.at_surface:
            if self._surfaced < 0.0:
                self._surfaced = t
            if self.fixed:
                drifts = False
            elif t - self._surfaced >= self.params.fix_time_s - _EPS:
                g, n = self.params.gps_sigma, self.normals
                self.ex, self.ey = g * n.next(), g * n.next()
                self.fixed = True
                self.fixes += 1
                self._var0, self._tau, self._bias = g * g, 0.0, 0.0
                drifts = False
        else:
            self._surfaced = -1.0
            self.fixed = False
        if drifts and dt > 0.0:  # drift (compiled: marine_sim.dynamics.kernels.nav_drift)
            self._tau += dt
            n1, n2 = self.normals.pair()
            self.ex, self.ey, self._bias = nav_drift(
                self.current.kernel, vehicle.surface_factor, vehicle.depth, x, y, self.ex,
                self.ey, t, dt, self._miss, self._q * math.sqrt(dt), n1, n2, self._bias)
        ex, ey = self.ex, self.ey
        err = math.hypot(ex, ey)
        self.updates += 1
        self.error_sum += err
        if err > self.error_max:
            self.error_max = err
        return ex, ey

    @property
    def uncertainty(self) -> float:
        """The vehicle's own 1-sigma estimate of its position error (m): ``u`` in the module
        docstring. It knows only the time drifted, its rates and its current model."""
        q = self._q
        return math.sqrt(self._var0 + q * q * self._tau + self._bias * self._bias)

    @property
    def needs_fix(self) -> bool:
        """Whether :attr:`uncertainty` exceeds ``fix_threshold_m``."""
        return self.uncertainty > self.params.fix_threshold_m

    def info(self) -> dict[str, float]:
        """The episode's navigation figures: the error's mean and maximum over the ticks
        (m), the error at the last tick and the number of fixes."""
        n = self.updates
        return {"nav_error_mean": self.error_sum / n if n else 0.0,
                "nav_error_max": self.error_max,
                "nav_error_final": math.hypot(self.ex, self.ey),
                "nav_fixes": self.fixes}


def make_navigation(params: NavigationParams, current: CurrentField,
                    rng: np.random.Generator | None) -> DeadReckoning | None:
    """The episode's drifting estimate, or None when the navigation is exact; ``rng`` is the
    navigation stream (needed when it drifts)."""
    if not params.drifts:
        return None
    if rng is None:
        raise ValueError("a drifting navigation needs its stream (nav_rng)")
    return DeadReckoning(params, current, rng)
