"""The water current's parameters (``task_params.current``) and their reading."""

from __future__ import annotations

import math
from dataclasses import dataclass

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


def _vortices(s: Section) -> tuple[Vortex, ...]:
    keys = ("x", "y", "radius", "speed")
    out = []
    for item in s.items("vortices", keys, what="{x, y, radius, speed}"):
        item.require(*keys, message="missing (a vortex needs x, y, radius, speed)")
        out.append(Vortex(item.num("x", 0.0, minimum=None), item.num("y", 0.0, minimum=None),
                          item.positive("radius", 1.0), item.num("speed", 0.0, minimum=None)))
    return tuple(out)


def read_current(root: Section) -> CurrentParams:
    """The ``current`` section of ``root`` (defaults where absent)."""
    d = CurrentParams()
    s = root.section("current", ("speed", "direction_deg", "shear", "vortices", "tidal_period_s",
                                 "tidal_amplitude", "tidal_phase_deg", "surface_factor"))
    return CurrentParams(
        speed=s.num("speed", d.speed),
        direction_deg=s.num("direction_deg", d.direction_deg, minimum=None),
        shear=s.num("shear", d.shear, minimum=None),
        vortices=_vortices(s),
        tidal_period_s=s.num("tidal_period_s", d.tidal_period_s),
        tidal_amplitude=s.prob("tidal_amplitude", d.tidal_amplitude),
        tidal_phase_deg=s.num("tidal_phase_deg", d.tidal_phase_deg, minimum=None),
        surface_factor=s.num("surface_factor", d.surface_factor),
    )
