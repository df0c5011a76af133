"""The compiled kernels (marine_sim.dynamics.kernels) against their own source run uncompiled.

Each kernel is numba-compiled unless ``MARINE_SIM_JIT=0`` (marine_sim.dynamics.jit); the same source
run as Python is the reference. Bound: bit-identical (``==`` on floats), for single calls on
random inputs and for whole episodes (a fresh interpreter with the switch off).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from typing import Any

import numpy as np
import pytest

from marine_sim.dynamics import kernels
from marine_sim.dynamics.jit import COMPILED

compiled_only = pytest.mark.skipif(not COMPILED, reason="the kernels run uncompiled")

_KERNEL_CALLS = """
import json, sys
import numpy as np
from marine_sim.dynamics import kernels as K
from marine_sim.dynamics.current import CurrentField
from marine_sim.dynamics.jit import COMPILED, data
from marine_sim.params import CurrentParams, Vortex
field = CurrentField(CurrentParams(
    speed=0.3, direction_deg=70.0, shear=0.0008, tidal_period_s=3000.0, tidal_amplitude=0.4,
    tidal_phase_deg=30.0, vortices=(Vortex(200.0, 250.0, 60.0, 0.5),
                                    Vortex(420.0, 380.0, 40.0, -0.3))), 600.0, 600.0)
cur = field.kernel
rng = np.random.default_rng(0)
out = [field.at(x, y, t) for x, y, t in rng.uniform([-50, -50, 0], [650, 650, 9000],
                                                    (2000, 3)).tolist()]
veh = rng.uniform(0.5, 3.0, K.VEH_SIZE)
veh[K.VEH_MASS], veh[K.VEH_TMAX], veh[K.VEH_H], veh[K.VEH_INV_H] = 150.0, 260.0, 2.0, 0.5
veh[K.VEH_TURN] = 0.5
veh = data(veh)
for k in range(500):
    wps = data(rng.uniform(0, 600, (k % 4, 2)))
    px, py = rng.uniform(0, 600, 2).tolist()
    vx, vy, ox, oy = rng.uniform(-2.5, 2.5, 4).tolist()
    theta, t = float(rng.uniform(-4, 4)), float(rng.uniform(0, 900))
    out.append(K.control_period(cur, veh, wps, 0, k % 2 == 0, ox, oy, px, py, vx, vy, theta,
                                t, [1.0, 0.0, 0.4][k % 3], [0.0, 0.2, -0.1][k % 3], k % 5 != 0))
for k in range(500):
    x, y = rng.uniform(0, 600, 2).tolist()
    ex, ey, n1, n2 = rng.standard_normal(4).tolist()
    out.append(K.nav_drift(cur, 1.25, [1.0, 0.3][k % 2], x, y, ex, ey,
                           float(rng.uniform(0, 900)), 2.0, [0.0, 0.2][k % 2], 0.1, n1, n2,
                           float(rng.uniform(0, 5))))
print(json.dumps([COMPILED, [repr(v) for v in out]]))
"""

_EPISODES = """
import json, sys
from bt_search.io.scenario_files import scenario_path
from bt_search.scenario.loader import load_scenario
from marine_sim.dynamics.jit import COMPILED
sc = load_scenario(scenario_path(sys.argv[1]))
out = [repr(sc.task.episode(sc.task.manual_tree, 100000 + k, "fast").info) for k in range(2)]
print(json.dumps([COMPILED, out]))
"""


def _compiled_and_plain(script: str, *args: str) -> tuple[list[str], list[str]]:
    """What ``script`` prints (its results as reprs) compiled and uncompiled, each in a
    fresh interpreter."""
    def run(jit: str) -> list[Any]:
        env = {**os.environ, "MARINE_SIM_JIT": jit}
        done = subprocess.run([sys.executable, "-c", script, *args], env=env,
                              capture_output=True, text=True, check=True)
        return json.loads(done.stdout)  # type: ignore[no-any-return]

    compiled, plain = run("1"), run("0")
    assert compiled[0] is True and plain[0] is False
    return compiled[1], plain[1]


@compiled_only
def test_the_kernels_are_their_uncompiled_source_bit_for_bit() -> None:
    compiled, plain = _compiled_and_plain(_KERNEL_CALLS)
    assert len(compiled) == 3000
    assert not any("np." in v for v in plain)  # Python floats, not numpy scalars
    for k, (a, b) in enumerate(zip(compiled, plain, strict=True)):
        assert a == b, k


def _same(a: float, b: float) -> bool:
    """Equal bit for bit (as repr: -0.0 and 0.0 differ, nan is nan)."""
    return repr(a) == repr(b)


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


@compiled_only
@pytest.mark.parametrize("scenario", ["marine", "marine-harbour"])
def test_episodes_are_those_of_the_uncompiled_source(scenario: str) -> None:
    compiled, plain = _compiled_and_plain(_EPISODES, scenario)
    assert compiled == plain


@compiled_only
def test_a_kernel_compiles_without_a_writable_cache(monkeypatch: pytest.MonkeyPatch) -> None:
    from numba.core import caching

    from marine_sim.dynamics.jit import kernel

    monkeypatch.setattr(caching.CacheImpl, "_locator_classes", [])  # no cache location at all

    def twice(x: float) -> float:
        return 2.0 * x

    with pytest.raises(RuntimeError):  # numba alone refuses
        import numba
        numba.njit(cache=True)(twice)
    assert kernel(twice)(1.5) == 3.0
