"""The water current field."""

from __future__ import annotations

import math

import pytest

from marine_sim.dynamics.current import CurrentField
from marine_sim.params import CurrentParams, Vortex


def test_uniform_current_points_where_it_flows() -> None:
    f = CurrentField(CurrentParams(speed=0.5, direction_deg=90.0), 600, 600)
    u, v = f.at(10.0, 20.0, 100.0)
    assert u == pytest.approx(0.0, abs=1e-12) and v == pytest.approx(0.5)
    assert f.steady


def test_shear_grows_to_the_left_of_the_flow() -> None:
    f = CurrentField(CurrentParams(speed=0.2, direction_deg=0.0, shear=0.001), 600, 600)
    assert f.at(300, 300, 0)[0] == pytest.approx(0.2)
    assert f.at(300, 400, 0)[0] == pytest.approx(0.3)  # 100 m to the left (north)
    assert f.at(300, 200, 0)[0] == pytest.approx(0.1)


def test_vortex_peaks_at_its_radius_and_turns_counter_clockwise() -> None:
    f = CurrentField(CurrentParams(speed=0.0, vortices=(Vortex(300, 300, 50, 0.4),)), 600, 600)
    speeds = {r: math.hypot(*f.at(300 + r, 300, 0)) for r in (10, 25, 50, 75, 150, 300)}
    assert speeds[50] == pytest.approx(0.4)
    assert max(speeds.values()) == speeds[50]
    assert speeds[300] == 0.0  # beyond the cut-off
    u, v = f.at(350, 300, 0)  # east of the centre: counter-clockwise flows north
    assert v > 0 and abs(u) < 1e-12


def test_tide_reverses_the_drift_with_full_amplitude() -> None:
    p = CurrentParams(speed=0.5, direction_deg=0.0, tidal_period_s=1000, tidal_amplitude=1.0)
    f = CurrentField(p, 600, 600)
    assert f.at(0, 0, 0)[0] == pytest.approx(0.5)
    assert f.at(0, 0, 500)[0] == pytest.approx(-0.5)
    assert f.at(0, 0, 250)[0] == pytest.approx(0.0, abs=1e-12)


def test_bound_holds_everywhere() -> None:
    p = CurrentParams(speed=0.6, direction_deg=30.0, shear=0.0005, tidal_period_s=300,
                      tidal_amplitude=0.5, vortices=(Vortex(200, 200, 40, 0.3),
                                                     Vortex(230, 210, 60, -0.2)))
    f = CurrentField(p, 600, 600)
    bound = f.bound(600, 600)
    worst = max(math.hypot(*f.at(x, y, t)) for x in range(0, 601, 20) for y in range(0, 601, 20)
                for t in (0, 75, 150, 225))
    assert worst <= bound
