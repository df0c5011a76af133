"""The side-scan's footprint of one ping: the strip its beams swept since the last ping.

A side-scan sonar looks to port and starboard along a *beam line* across the vehicle's
heading ``h`` (unit vector), through the vehicle at ``p``. The seabed point ``P`` is ahead
of the beam line when ``f = (P - p) . h > 0``; its signed ground range across the track is
``s = (P - p) . n`` with ``n`` the heading turned 90 degrees counter-clockwise (``s > 0``:
port, ``s < 0``: starboard).

A :class:`Strip` joins the previous ping's pose ``(p0, h0)`` and this one's ``(p1, h1)``:
``P`` is in it when the beam line passed over it, i.e. it was ahead of the previous beam line
and is not ahead of this one (``f0 > 0 >= f1``), at a ground range ``|s|`` in
``(nadir_gap, max_range]``, ``s`` interpolated between ``s0`` and ``s1`` at the crossing
(``t = f0 / (f0 - f1)``), and within ``max_range + length`` of this ping (``length`` the
distance between the pings: the bound of a straight leg's strip). Consecutive strips of a
pass therefore tile the seabed: on a straight leg (crabbing or not) each point lies in
exactly one of them. In a turn the outer side is a fan (cut at that bound: in a turn of 60
degrees between pings, the most this vehicle turns in a 2 s tick, it reaches 8% beyond);
on the inner side the beam lines cross (at the turn's centre), and what lies beyond the
crossing was swept backwards and counts in neither strip.
"""

from __future__ import annotations

import math

from mypy_extensions import mypyc_attr

__all__ = ["Strip"]


@mypyc_attr(allow_interpreted_subclasses=True)
class Strip:
    """The footprint between two pings (see the module docstring); immutable.

    Built from the two poses' positions and unit heading vectors (each ping's are the next
    strip's previous ones); :meth:`between` takes headings as angles."""

    __slots__ = ("gap", "h0", "h1", "length", "rmax", "x0", "x1", "y0", "y1")

    def __init__(self, x0: float, y0: float, hx0: float, hy0: float, x1: float, y1: float,
                 hx1: float, hy1: float, gap: float, rmax: float):
        self.x0, self.y0, self.x1, self.y1 = x0, y0, x1, y1
        self.h0 = (hx0, hy0)
        self.h1 = (hx1, hy1)
        self.gap, self.rmax = gap, rmax
        dx, dy = x1 - x0, y1 - y0
        self.length = math.sqrt(dx * dx + dy * dy)
        """m: the track's length over the strip (the distance between the pings)."""

    @classmethod
    def between(cls, x0: float, y0: float, heading0: float, x1: float, y1: float,
                heading1: float, gap: float, rmax: float) -> Strip:
        """The strip from a ping at ``(x0, y0)`` heading ``heading0`` (rad, ccw from east)
        to one at ``(x1, y1)`` heading ``heading1``."""
        return cls(x0, y0, math.cos(heading0), math.sin(heading0), x1, y1,
                   math.cos(heading1), math.sin(heading1), gap, rmax)

    @property
    def reach(self) -> float:
        """m: every point of the strip lies within this distance of this ping's position
        (``max_range + length``)."""
        return self.rmax + self.length

    def box(self) -> tuple[float, float, float, float]:
        """``(x0, y0, x1, y1)``: a box holding the strip (this ping's position
        :attr:`reach` out each way)."""
        r = self.rmax + self.length
        return (self.x1 - r, self.y1 - r, self.x1 + r, self.y1 + r)

    def offset(self, px: float, py: float) -> float:
        """The signed ground range (``+`` port, ``-`` starboard) at which the beams crossed
        ``(px, py)``, when it lies in the strip; else NaN."""
        hx0, hy0 = self.h0
        hx1, hy1 = self.h1
        ax, ay = px - self.x0, py - self.y0
        f0 = ax * hx0 + ay * hy0
        if not f0 > 0.0:
            return math.nan
        bx, by = px - self.x1, py - self.y1
        f1 = bx * hx1 + by * hy1
        if f1 > 0.0:
            return math.nan
        reach = self.rmax + self.length
        if bx * bx + by * by > reach * reach:  # beyond a sharp turn's fan
            return math.nan
        s0 = ay * hx0 - ax * hy0
        s1 = by * hx1 - bx * hy1
        s = s0 + (s1 - s0) * (f0 / (f0 - f1))
        r = s if s >= 0.0 else -s
        if self.gap < r <= self.rmax:
            return s
        return math.nan

    def across(self, px: float, py: float) -> float:
        """The signed ground range of ``(px, py)`` across the track at this ping (``+``
        port): the range a detection there is reported at."""
        hx1, hy1 = self.h1
        return (py - self.y1) * hx1 - (px - self.x1) * hy1

    def point(self, t: float, s: float) -> tuple[float, float]:
        """The point at signed ground range ``s`` on the beam line a share ``t`` of the way
        from the previous ping to this one (the poses interpolated linearly)."""
        (hx0, hy0), (hx1, hy1) = self.h0, self.h1
        hx, hy = hx0 + (hx1 - hx0) * t, hy0 + (hy1 - hy0) * t
        norm = math.hypot(hx, hy)
        if norm > 0.0:
            hx, hy = hx / norm, hy / norm
        else:  # an about-turn within one tick: this ping's heading
            hx, hy = hx1, hy1
        x = self.x0 + (self.x1 - self.x0) * t
        y = self.y0 + (self.y1 - self.y0) * t
        return x - s * hy, y + s * hx

    @property
    def area(self) -> float:
        """m^2 swept on a straight leg: both sides, ``length`` along, the beam's reach
        across (outside the nadir gap)."""
        hx, hy = self.h1
        along = abs((self.x1 - self.x0) * hx + (self.y1 - self.y0) * hy)
        return 2.0 * (self.rmax - self.gap) * along
