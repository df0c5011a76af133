"""Simulator robustness: over the valid task_params ranges (hypothesis), episodes never raise,
never produce NaN positions or velocities, and never give negative or non-finite rewards."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bt_search.grammar.core import make_grammar
from bt_search.grammar.rollout import random_tree
from marine_sim.task import GROUPS, make_task
from marine_sim.trace import TraceRecorder

GRAMMAR = make_grammar("structured", GROUPS, "coverage")

params = st.fixed_dictionaries({
    "area": st.fixed_dictionaries({"width": st.floats(150, 1500), "height": st.floats(150, 1500)}),
    "duration_s": st.sampled_from([40.0, 120.0, 240.0]),
    "current": st.fixed_dictionaries({
        "speed": st.floats(0.0, 1.2),
        "direction_deg": st.floats(-360, 360),
        "shear": st.floats(0.0, 0.0005),
        "tidal_period_s": st.sampled_from([0, 300, 1200]),
        "tidal_amplitude": st.floats(0.0, 0.3),
    }),
    "sensor": st.fixed_dictionaries({
        "max_range": st.floats(0.0, 150.0),
        "p_max": st.floats(0.0, 1.0),
        "false_alarm_rate": st.floats(0.0, 0.5),
    }),
    "entities": st.fixed_dictionaries({
        "targets": st.integers(0, 12), "mines": st.integers(0, 12),
        "objects": st.integers(0, 12), "clutter": st.integers(0, 30),
    }),
})


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(p=params, seed=st.integers(0, 2**31 - 1), tree_seed=st.integers(0, 2**31 - 1))
def test_episodes_stay_finite_and_non_negative(p: dict[str, object], seed: int,
                                               tree_seed: int) -> None:
    task = make_task(p)
    for tree in (task.manual_tree, random_tree(GRAMMAR, np.random.default_rng(tree_seed))):
        assert tree is not None
        trace = TraceRecorder()
        result = task.episode(tree, seed, recorder=trace)
        assert math.isfinite(result.reward) and result.reward >= 0
        for f in trace.frames:
            assert all(math.isfinite(v) for v in (f.x, f.y, f.vx, f.vy, f.heading, f.reward)), f
        assert all(math.isfinite(float(v)) for v in result.info.values())
