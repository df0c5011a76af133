"""The compiled kernels (marine_sim.kernels) against their own source run uncompiled.

Each kernel is numba-compiled unless ``MARINE_SIM_JIT=0`` (marine_sim.jit); the same source
run as Python is the reference. Bound: bit-identical (``==`` on floats), for single calls on
random inputs and for whole episodes (a fresh interpreter with the switch off).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from marine_sim import kernels
from marine_sim.current import CurrentField
from marine_sim.jit import COMPILED
from marine_sim.params import CurrentParams, Vortex

compiled_only = pytest.mark.skipif(not COMPILED, reason="the kernels run uncompiled")

_FIELD = CurrentField(CurrentParams(
    speed=0.3, direction_deg=70.0, shear=0.0008, tidal_period_s=3000.0, tidal_amplitude=0.4,
    tidal_phase_deg=30.0, vortices=(Vortex(200.0, 250.0, 60.0, 0.5),
                                    Vortex(420.0, 380.0, 40.0, -0.3))), 600.0, 600.0)


def _same(a: object, b: object) -> bool:
    """Equal, bit for bit (as repr, so that -0.0 and 0.0 differ)."""
    return repr(a) == repr(b)


def _uncompiled(f: Callable[..., Any]) -> Callable[..., Any]:
    """The Python function a numba dispatcher compiled."""
    return f.py_func  # type: ignore[attr-defined, no-any-return]


@compiled_only
def test_the_current_field_is_its_uncompiled_source() -> None:
    rng = np.random.default_rng(0)
    f = kernels.current_at
    for x, y, t in rng.uniform([-50, -50, 0], [650, 650, 9000], (2000, 3)).tolist():
        assert _same(f(_FIELD.kernel, x, y, t), _uncompiled(f)(_FIELD.kernel, x, y, t))


@compiled_only
def test_a_control_period_is_its_uncompiled_source() -> None:
    rng = np.random.default_rng(1)
    veh = np.zeros(kernels.VEH_SIZE)
    veh[:] = rng.uniform(0.5, 3.0, kernels.VEH_SIZE)
    veh[kernels.VEH_MASS], veh[kernels.VEH_TMAX], veh[kernels.VEH_H] = 150.0, 260.0, 2.0
    veh[kernels.VEH_INV_H], veh[kernels.VEH_TURN] = 0.5, 0.5
    f = kernels.control_period
    for k in range(500):
        wps = rng.uniform(0, 600, (k % 4, 2))
        px, py = rng.uniform(0, 600, 2).tolist()
        vx, vy, ox, oy = rng.uniform(-2.5, 2.5, 4).tolist()
        theta, t = rng.uniform(-4, 4), rng.uniform(0, 900)
        d0 = [1.0, 0.0, 0.4][k % 3]
        args = (_FIELD.kernel, veh, wps, 0, k % 2 == 0, ox, oy, px, py, vx, vy, theta, t, d0,
                [0.0, 0.2, -0.1][k % 3], k % 5 != 0)
        assert _same(f(*args), _uncompiled(f)(*args))


@compiled_only
def test_the_navigation_drift_is_its_uncompiled_source() -> None:
    rng = np.random.default_rng(2)
    f = kernels.nav_drift
    for k in range(500):
        x, y = rng.uniform(0, 600, 2).tolist()
        ex, ey, n1, n2 = rng.standard_normal(4).tolist()
        args = (_FIELD.kernel, 1.25, [1.0, 0.3][k % 2], x, y, ex, ey, rng.uniform(0, 900),
                2.0, [0.0, 0.2][k % 2], 0.1, n1, n2, rng.uniform(0, 5))
        assert _same(f(*args), _uncompiled(f)(*args))


def test_py_hypot_is_cpythons_math_hypot() -> None:
    rng = np.random.default_rng(3)
    n = 20000
    xs = rng.standard_normal(n) * 10.0 ** rng.integers(-300, 300, n)
    ys = rng.standard_normal(n) * 10.0 ** rng.integers(-300, 300, n)
    pairs = [*zip(xs.tolist(), ys.tolist(), strict=True), *rng.uniform(-3, 3, (n, 2)).tolist(),
             (0.0, 0.0), (-0.0, 3.0), (5e-324, 0.0), (1e-310, 3e-310), (1e308, 1e308),
             (math.inf, 1.0), (math.inf, math.nan)]
    for x, y in pairs:
        assert _same(kernels.py_hypot(x, y), math.hypot(x, y)), (x, y)
    assert math.isnan(kernels.py_hypot(math.nan, 1.0))


_EPISODES = """
import json, sys
from bt_search.io.scenario_files import scenario_path
from bt_search.scenario.loader import load_scenario
from marine_sim.jit import COMPILED
sc = load_scenario(scenario_path(sys.argv[1]))
out = [repr(sc.task.episode(sc.task.manual_tree, 100000 + k, "fast").info) for k in range(2)]
print(json.dumps([COMPILED, out]))
"""


@compiled_only
@pytest.mark.parametrize("scenario", ["marine", "marine-harbour"])
def test_episodes_are_those_of_the_uncompiled_source(scenario: str) -> None:
    def run(jit: str) -> list[object]:
        env = {**os.environ, "MARINE_SIM_JIT": jit}
        done = subprocess.run([sys.executable, "-c", _EPISODES, scenario], env=env,
                              capture_output=True, text=True, check=True)
        return json.loads(done.stdout)  # type: ignore[no-any-return]

    compiled, plain = run("1"), run("0")
    assert compiled[0] is True and plain[0] is False
    assert compiled[1] == plain[1]
