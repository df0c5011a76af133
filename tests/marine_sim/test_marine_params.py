"""task_params validation: errors name the key; extreme but valid settings run."""

from __future__ import annotations

import math
from collections.abc import Iterator

import pytest
import yaml

from bt_search.errors import ScenarioError
from marine_sim.params import MarineParams, parse_params
from marine_sim.task import make_task


def test_defaults() -> None:
    assert parse_params({}) == MarineParams()
    assert parse_params(None) == MarineParams()
    p = MarineParams()
    assert p.integrator == "exact" and p.steps_per_tick == 1 and p.n_ticks == 450
    stepped = parse_params({"integrator": "stepped"})
    assert stepped.physics_dt_s == 0.5 and stepped.steps_per_tick == 4


@pytest.mark.parametrize("params,message", [
    ({"curent": {}}, r"^task_params\.curent: unknown key \(did you mean 'current'\?\)"),
    ({"current": {"sped": 1}}, r"^task_params\.current\.sped: unknown key \(did you mean 'speed'"),
    ({"vehicle": {"max_sped": 1}}, r"^task_params\.vehicle\.max_sped: unknown key"),
    ({"sensor": {"confusion": {"targt": {}}}}, r"task_params\.sensor\.confusion\.targt: unknown"),
    ({"current": {"speed": -1}},
     r"^task_params\.current\.speed: expected a number >= 0, got -1$"),
    ({"duration_s": "long"}, r"^task_params\.duration_s: expected a number > 0, got a string"),
    ({"current": "strong"}, r"^task_params\.current: expected a mapping, got a string"),
    ({"entities": {"mines": 2.5}}, r"^task_params\.entities\.mines: expected an integer"),
    ({"entities": {"targets": -1}},
     r"^task_params\.entities\.targets: expected an integer in \[0, 10000\], got -1"),
    ({"roadmap": {"waypoints": 5000}}, r"^task_params\.roadmap\.waypoints: expected an integer"),
    ({"entities": {"clutter": True}}, r"^task_params\.entities\.clutter: expected an integer"),
    ({"sensor": {"p_max": 1.5}}, r"^task_params\.sensor\.p_max: expected a number in \[0, 1\]"),
    ({"belief": {"found": -0.1}}, r"^task_params\.belief\.found: expected a number in \[0, 1\]"),
    ({"belief": {"likely": 0.95}}, r"^task_params\.belief\.likely: expected a probability <="),
    ({"current": {"tidal_amplitude": 2}}, r"^task_params\.current\.tidal_amplitude: expected"),
    ({"sensor": {"confusion": {"mine": {"clutter": 0.5, "target": 0.5, "mine": 0.5,
                                        "object": 0.0}}}},
     r"^task_params\.sensor\.confusion\.mine: probabilities must sum to 1, got 1\.5"),
    ({"sensor": {"confusion": {"mine": {"mine": 1.0}}}},
     r"^task_params\.sensor\.confusion\.mine: missing clutter, target, object"),
    ({"belief": {"prior": {"nothing": 0.5, "target": 0.5, "mine": 0.5, "object": -0.5}}},
     r"^task_params\.belief\.prior\.object: expected a number in \[0, 1\]"),
    ({"area": {"width": 0}}, r"^task_params\.area\.width: expected a number > 0, got 0"),
    ({"area": {"height": -5}}, r"^task_params\.area\.height: expected a number > 0"),
    ({"duration_s": 0}, r"^task_params\.duration_s: expected a number > 0, got 0"),
    ({"physics_dt_s": 0}, r"^task_params\.physics_dt_s: expected a number > 0, got 0"),
    ({"tick_period_s": -1}, r"^task_params\.tick_period_s: expected a number > 0"),
    ({"tick_period_s": 1.2, "physics_dt_s": 0.5},
     r"^task_params\.tick_period_s: expected a whole multiple of physics_dt_s \(0\.5\), got "
     r"1\.2"),
    ({"duration_s": 1.0}, r"^task_params\.duration_s: expected at least one tick period"),
    ({"roadmap": {"waypoints": 0}}, r"^task_params\.roadmap\.waypoints: expected a positive"),
    ({"comms": {"radius": 0}}, r"^task_params\.comms\.radius: expected a number > 0"),
    ({"base": {"x": 900}}, r"^task_params\.base\.x: expected a number in \[0, 600\], got 900"),
    ({"base": {"radius": 3}}, r"^task_params\.base\.radius: unknown key"),
    ({"vehicle": {"max_speed": 0}}, r"^task_params\.vehicle\.max_speed: expected a number > 0"),
    ({"vehicle": {"mass": -3}}, r"^task_params\.vehicle\.mass: expected a number > 0"),
    ({"vehicle": {"max_thrust": 50}},
     r"^task_params\.vehicle\.max_thrust: 50 N cannot hold vehicle\.max_speed = 2\.5 m/s"),
    ({"current": {"vortices": [{"x": 1, "y": 2, "radius": 3}]}},
     r"^task_params\.current\.vortices\[0\]\.speed: missing"),
    ({"current": {"vortices": {"x": 1}}}, r"^task_params\.current\.vortices: expected a list"),
    ({"current": {"speed": float("nan")}}, r"^task_params\.current\.speed: expected a finite"),
])
def test_bad_task_params_name_the_key(params: dict, message: str) -> None:
    with pytest.raises(ScenarioError, match=message):
        make_task(params)


def test_current_the_vehicle_can_never_beat_is_rejected() -> None:
    with pytest.raises(ScenarioError, match=r"^task_params\.current\.speed: .*never beat.*"
                                            r"vehicle\.max_speed = 2\.5 m/s"):
        make_task({"current": {"speed": 2.5, "surface_factor": 1.0}})
    with pytest.raises(ScenarioError, match=r"^task_params\.current\.speed: "):
        make_task({"current": {"speed": 2.1}})  # 2.1 * surface_factor 1.25 > 2.5
    with pytest.raises(ScenarioError, match=r"^task_params\.current: the current reaches"):
        make_task({"current": {"speed": 1.0, "vortices": [
            {"x": 100, "y": 100, "radius": 50, "speed": 1.2}]}})
    with pytest.raises(ScenarioError, match=r"^task_params\.current: "):
        make_task({"current": {"speed": 0.5, "shear": 0.01}})
    make_task({"current": {"speed": 1.9}})  # 1.9 * 1.25 < 2.5: fine


def _finite(info: dict) -> bool:
    return all(math.isfinite(v) for v in info.values())


def test_no_entities_runs_and_ends_at_once() -> None:
    task = make_task({"entities": {"targets": 0, "mines": 0, "objects": 0, "clutter": 0}})
    r = task.episode(task.manual_tree, 1)
    assert r.reward == 0.0 and r.info["finished"] == 1.0 and _finite(dict(r.info))


def test_only_clutter_leaves_nothing_to_earn() -> None:
    task = make_task({"entities": {"targets": 0, "mines": 0, "objects": 0, "clutter": 20}})
    r = task.episode(task.manual_tree, 2)
    assert r.reward == 0.0 and r.info["sim_time"] == 0.0 and r.info["finished"] == 1.0


def test_single_target_episode_can_finish_early() -> None:
    task = make_task({"entities": {"targets": 1, "mines": 0, "objects": 0, "clutter": 0},
                      "comms": {"x": 300, "y": 60, "radius": 150}})
    results = [task.episode(task.manual_tree, s) for s in range(6)]
    done = [r for r in results if r.info["finished"]]
    assert done and all(r.reward == 3.0 and r.info["sim_time"] < 900 for r in done)


def test_500_entities_run() -> None:
    task = make_task({"entities": {"targets": 125, "mines": 125, "objects": 125,
                                   "clutter": 125}, "duration_s": 300})
    r = task.episode(task.manual_tree, 3)
    assert r.reward > 0 and _finite(dict(r.info))


def test_zero_sensor_range_runs() -> None:
    task = make_task({"sensor": {"max_range": 0}, "duration_s": 300})
    r = task.episode(task.manual_tree, 4)
    assert r.reward == 0.0 and r.info["detections"] == 0 and _finite(dict(r.info))


def test_extreme_but_valid_physics_runs() -> None:
    task = make_task({"physics_dt_s": 2.0, "tick_period_s": 2.0, "duration_s": 300,
                      "current": {"speed": 1.9, "direction_deg": 200, "tidal_period_s": 100,
                                  "tidal_amplitude": 1.0},
                      "vehicle": {"dive_time_s": 0, "surface_time_s": 0, "mass": 5},
                      "sensor": {"false_alarm_rate": 20, "p_max": 1.0},
                      "belief": {"found": 0.5, "likely": 0.0, "drop": 1.0},
                      "roadmap": {"waypoints": 1, "k_nearest": 1}})
    r = task.episode(task.manual_tree, 5)
    assert _finite(dict(r.info))


def _schema_keys(schema: dict, path: str) -> Iterator[tuple[str, dict]]:
    for key, prop in schema.get("properties", {}).items():
        yield f"{path}.{key}", prop
        yield from _schema_keys(prop, f"{path}.{key}")


def test_the_params_schema_and_the_key_listing_agree() -> None:
    """Every key ``parse_params`` reads is in the documented listing of marine_sim.params
    (with its default), and nothing else is; the schema's descriptions come from it."""
    import marine_sim.params
    from marine_sim.params.marine import params_schema
    from marine_sim.params.reader import key_docs

    schema = params_schema()
    docs = key_docs(marine_sim.params.__doc__ or "")
    keys = dict(_schema_keys(schema, "task_params"))
    assert set(keys) == set(docs)
    listing = yaml.safe_load("\n".join(
        line.split("#")[0] for line in (marine_sim.params.__doc__ or "").splitlines()
        if line.startswith("    ")))
    for path, prop in keys.items():
        documented: object = listing
        for step in path.split(".")[1:]:
            documented = documented.get(step) if isinstance(documented, dict) else None
        derived = isinstance(documented, str) and not isinstance(prop.get("default"), str)
        if "default" in prop and not isinstance(documented, dict) and not derived:
            assert documented == prop["default"], path  # (a formula documents a derived one)
        if docs[path]:
            assert prop["description"].startswith(docs[path]), path
    speed = schema["properties"]["current"]["properties"]["speed"]
    number = {"type": "number", "minimum": 0}
    assert speed == {"description": "uniform drift (m/s); ranged (a number, or a range "
                     "[lo, hi] drawn per world)",
                     "oneOf": [number, {"type": "array", "items": number, "minItems": 2,
                                        "maxItems": 2}], "default": 0.3}
