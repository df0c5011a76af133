"""The water current's parameters (``task_params.current``) and their reading.

``speed``, ``direction_deg``, ``shear`` and each vortex's ``x``, ``y``, ``radius`` and
``speed`` may be ranges ``[lo, hi]`` drawn per world (:mod:`~marine_sim.params.family`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from marine_sim.params.family import Ranges
from marine_sim.params.reader import Section

__all__ = ["CurrentParams", "Vortex", "read_current"]


@dataclass(frozen=True)
class Vortex:
    """An eddy: tangential speed ``speed`` (m/s, + counter-clockwise) peaks at ``radius``."""

    x: float
    y: float
    radius: float
    speed: float


@dataclass(frozen=True)
class CurrentParams:
    speed: float = 0.3
    direction_deg: float = 90.0
    shear: float = 0.0
    vortices: tuple[Vortex, ...] = ()
    tidal_period_s: float = 0.0
    tidal_amplitude: float = 0.0
    tidal_phase_deg: float = 0.0
    surface_factor: float = 1.25

    def max_speed_bound(self, width: float, height: float) -> float:
        """An upper bound of the current's speed anywhere in the area, at any time, at depth."""
        half_diagonal = 0.5 * math.hypot(width, height)
        return (abs(self.speed) + abs(self.shear) * half_diagonal
                + sum(abs(v.speed) for v in self.vortices))


def _vortices(s: Section, ranges: Ranges) -> tuple[Vortex, ...]:
    keys = ("x", "y", "radius", "speed")
    out = []
    for i, item in enumerate(s.items("vortices", keys, what="{x, y, radius, speed}")):
        item.require(*keys, message="missing (a vortex needs x, y, radius, speed)")
        at = ("current", "vortices", i)
        out.append(Vortex(
            ranges.take((*at, "x"), item.span("x", 0.0, minimum=None)),
            ranges.take((*at, "y"), item.span("y", 0.0, minimum=None)),
            ranges.take((*at, "radius"), item.span("radius", 1.0, positive=True)),
            ranges.take((*at, "speed"), item.span("speed", 0.0, minimum=None))))
    return tuple(out)


def read_current(root: Section, ranges: Ranges) -> CurrentParams:
    """The ``current`` section of ``root`` (defaults where absent); ranged keys go to
    ``ranges``."""
    d = CurrentParams()
    s = root.section("current", ("speed", "direction_deg", "shear", "vortices", "tidal_period_s",
                                 "tidal_amplitude", "tidal_phase_deg", "surface_factor"))
    return CurrentParams(
        speed=ranges.take(("current", "speed"), s.span("speed", d.speed)),
        direction_deg=ranges.take(("current", "direction_deg"),
                                  s.span("direction_deg", d.direction_deg, minimum=None)),
        shear=ranges.take(("current", "shear"), s.span("shear", d.shear, minimum=None)),
        vortices=_vortices(s, ranges),
        tidal_period_s=s.num("tidal_period_s", d.tidal_period_s),
        tidal_amplitude=s.prob("tidal_amplitude", d.tidal_amplitude),
        tidal_phase_deg=s.num("tidal_phase_deg", d.tidal_phase_deg, minimum=None),
        surface_factor=s.num("surface_factor", d.surface_factor),
    )
