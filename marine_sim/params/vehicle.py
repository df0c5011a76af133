"""The vehicle's parameters (``task_params.vehicle``) and their reading."""

from __future__ import annotations

import math
from dataclasses import dataclass

from bt_search.errors import ScenarioError
from marine_sim.params.reader import Section

__all__ = ["VehicleParams", "read_vehicle"]


@dataclass(frozen=True)
class VehicleParams:
    max_speed: float = 2.5
    max_thrust: float = 260.0
    mass: float = 150.0
    drag_linear: float = 15.0
    drag_quadratic: float = 20.0
    turn_rate_deg_s: float = 30.0
    dive_time_s: float = 20.0
    surface_time_s: float = 15.0
    waypoint_radius: float = 8.0

    @property
    def terminal_speed(self) -> float:
        """The fastest the full thrust can push the vehicle through still water (m/s)."""
        a, b, c = self.drag_quadratic, self.drag_linear, -self.max_thrust
        if a == 0.0:
            return -c / b if b > 0 else math.inf
        return (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)

    @property
    def max_current(self) -> float:
        """The stated maximum current the vehicle can beat (exclusive): its ``max_speed``.

        Crabbing at full speed through the water, the ground speed towards a waypoint is
        ``d.c + sqrt((d.c)^2 - |c|^2 + max_speed^2)`` (d the unit direction, c the current),
        positive for every direction whenever ``|c| < max_speed``.
        """
        return self.max_speed


def read_vehicle(root: Section) -> VehicleParams:
    """The ``vehicle`` section of ``root``; its thrust must hold ``max_speed`` against drag."""
    d = VehicleParams()
    s = root.section("vehicle", ("max_speed", "max_thrust", "mass", "drag_linear",
                                 "drag_quadratic", "turn_rate_deg_s", "dive_time_s",
                                 "surface_time_s", "waypoint_radius"))
    v = VehicleParams(
        max_speed=s.positive("max_speed", d.max_speed),
        max_thrust=s.positive("max_thrust", d.max_thrust),
        mass=s.positive("mass", d.mass),
        drag_linear=s.positive("drag_linear", d.drag_linear),
        drag_quadratic=s.num("drag_quadratic", d.drag_quadratic),
        turn_rate_deg_s=s.positive("turn_rate_deg_s", d.turn_rate_deg_s),
        dive_time_s=s.num("dive_time_s", d.dive_time_s),
        surface_time_s=s.num("surface_time_s", d.surface_time_s),
        waypoint_radius=s.positive("waypoint_radius", d.waypoint_radius),
    )
    if v.terminal_speed < v.max_speed:
        need = v.drag_linear * v.max_speed + v.drag_quadratic * v.max_speed ** 2
        raise ScenarioError(
            f"{s.path('max_thrust')}: {v.max_thrust:g} N cannot hold vehicle.max_speed = "
            f"{v.max_speed:g} m/s against drag (needs at least {need:.4g} N)")
    return v
