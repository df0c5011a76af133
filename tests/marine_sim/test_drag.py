"""The ``exact`` integrator against the fine-step reference (RK4, 200 substeps a period).

Stated bounds (the whole-route one in docs/marine.md, "Integrator"): over a whole 900 s
episode's route (the lane pattern of a family world, with a surfacing and a dive), the exact
integrator's track stays within 0.5 m of the reference's at a 2 s control period and within
0.05 m at 0.5 s (measured: 0.25 m and 0.013 m); over one period from any state, within 0.6 m
and 0.2 m/s.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from marine_sim.dynamics.drag import exact_period, reference_period
from marine_sim.task import make_task

MASS, C1, C2 = 150.0, 15.0, 20.0
FAMILY = Path(__file__).resolve().parents[2] / "scenarios" / "marine.yaml"


def _eddy(ex: float, ey: float):
    def current(x: float, y: float, s: float) -> tuple[float, float]:
        rx, ry = x - ex, y - ey
        f = 0.5 * math.exp(-0.5 * (rx * rx + ry * ry) / 900.0)
        return 0.3 - f * ry / 30.0, 0.1 + f * rx / 30.0
    return current


def test_linear_drag_in_a_uniform_current_is_exact() -> None:
    rng = np.random.default_rng(0)
    for _ in range(50):
        vx, vy, cx, cy = rng.uniform(-2, 2, 4)
        thrust, theta = rng.uniform(0, 260), rng.uniform(-math.pi, math.pi)
        omega = math.radians(rng.uniform(-30, 30))
        args = (3.0, 4.0, vx, vy, complex(cx, cy), None, thrust, theta, omega, 2.0, MASS, C1,
                0.0)
        a, b = exact_period(*args), reference_period(*args)
        assert a[:4] == pytest.approx(b[:4], abs=1e-6)
        assert a[4] == pytest.approx(b[4], rel=0.1, abs=0.05)  # arc length: Simpson's rule


def test_one_period_from_any_state_is_close_to_the_reference() -> None:
    rng = np.random.default_rng(1)
    worst_p = worst_v = 0.0
    for _ in range(300):
        vx, vy = rng.uniform(-2.5, 2.5, 2)
        thrust, theta = rng.uniform(0, 260), rng.uniform(-math.pi, math.pi)
        omega = math.radians(rng.uniform(-30, 30))
        current = _eddy(*rng.uniform(0, 100, 2))
        args = (0.0, 0.0, vx, vy, complex(*current(0.0, 0.0, 0.0)), current, thrust, theta,
                omega, 2.0, MASS, C1, C2)
        a, b = exact_period(*args), reference_period(*args)
        worst_p = max(worst_p, math.hypot(a[0] - b[0], a[1] - b[1]))
        worst_v = max(worst_v, math.hypot(a[2] - b[2], a[3] - b[3]))
    assert worst_p < 0.6 and worst_v < 0.2


def _track(seed: int, integrator: str, dt: float) -> np.ndarray:
    params = yaml.safe_load(FAMILY.read_text())["task_params"]
    world = make_task({**params, "integrator": integrator, "physics_dt_s": dt}).world(seed)
    v = world.vehicle
    v.command("test", list(world.lanes.points))
    out = []
    for k in range(450):
        out.append(v.position())
        if k == 150:
            v.surface()
        elif k == 200:
            v.dive()
        world.step_physics(round(2.0 / dt))
    return np.array(out)


@pytest.mark.parametrize(("dt", "bound"), [(2.0, 0.5), (0.5, 0.05)])
def test_a_whole_route_stays_within_the_bound_of_the_reference(dt: float, bound: float) -> None:
    for seed in (100000, 100001, 100002):
        exact, ref = _track(seed, "exact", dt), _track(seed, "reference", dt)
        assert float(np.max(np.hypot(*(exact - ref).T))) < bound
        assert np.ptp(exact[:, 0]) > 300  # the route was really flown


def test_the_control_period_is_a_coarser_pilot_than_a_continuous_one() -> None:
    """Not integration error but the model: the pilot's command held for 2 s departs from a
    pilot updated every 20 ms (``stepped`` at 0.02 s) by up to 11-17 m at lane turns on these
    routes; at 0.5 s by 1-3.5 m (the old ``stepped`` 0.5 s model: 9-10 m)."""
    for seed in (100000, 100001, 100002):
        continuous = _track(seed, "stepped", 0.02)
        off = {dt: float(np.max(np.hypot(*(_track(seed, "exact", dt) - continuous).T)))
               for dt in (2.0, 0.5)}
        old = float(np.max(np.hypot(*(_track(seed, "stepped", 0.5) - continuous).T)))
        assert 5.0 < off[2.0] < 20.0 and off[0.5] < 5.0 and 5.0 < old < 12.0
