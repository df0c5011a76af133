"""Same seed, same episode: bit for bit, across copies, runtimes and processes."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

import pytest
import yaml

from bt_search.runtime.runner import build_runner
from marine_sim.behaviours import leaf_factory
from marine_sim.task import make_task
from marine_sim.trace import Frame, TraceRecorder
from marine_sim.world import World

PARAMS = {"current": {"speed": 0.6, "direction_deg": 20, "shear": 0.0005,
                      "vortices": [{"x": 300, "y": 300, "radius": 70, "speed": 0.3}],
                      "tidal_period_s": 800, "tidal_amplitude": 0.4}}
with open(pathlib.Path(__file__).resolve().parents[2] / "scenarios"
          / "marine-classic.yaml",
          encoding="utf-8") as _f:
    FAMILY = yaml.safe_load(_f)["task_params"]
"""The default family before drift (marine-classic): ranged layouts, calibrated belief, inert
mines, lane coverage."""
with open(pathlib.Path(__file__).resolve().parents[2] / "scenarios"
          / "marine-harbour.yaml", encoding="utf-8") as _f:
    HARBOUR = yaml.safe_load(_f)["task_params"]
"""The harbour: piers, a wreck and a shoal the vehicle can hit (marine_sim.map.obstacles)."""
DRIFT = {**FAMILY, "navigation": {"model": "dead_reckoning"}}
"""The default family navigating by a drifting estimate (marine_sim.dynamics.navigation)."""
SIDE_SCAN = {**FAMILY, "sensor": {"model": "side_scan"}}
"""The default family with the side-scan sonar (marine_sim.sensing.sidescan)."""
BOTH = {**DRIFT, "sensor": {"model": "side_scan"}}
"""Both: the side-scan's strips are swept by the true track, its contacts recorded in the
drifting estimate's frame."""


def _trace(seed: int, runtime: str = "fast",
           params: dict[str, object] = PARAMS) -> tuple[list[Frame], float]:
    task = make_task(params)
    rec = TraceRecorder()
    result = task.episode(task.manual_tree, seed, runtime=runtime, recorder=rec)
    return rec.frames, result.reward


@pytest.mark.parametrize("params", [PARAMS, FAMILY], ids=["current", "family"])
def test_same_seed_gives_an_identical_trajectory_and_return(params: dict[str, object]) -> None:
    a, ra = _trace(5, params=params)
    b, rb = _trace(5, params=params)
    assert ra == rb
    assert len(a) == len(b)
    for i, (fa, fb) in enumerate(zip(a, b, strict=True)):
        assert fa == fb, f"tick {i} differs"


def test_different_seeds_give_different_worlds() -> None:
    task = make_task({})
    a, b = task.layout(1), task.layout(2)
    assert a.placement != b.placement and a.roadmap.xs != b.roadmap.xs


def _state(world: World) -> tuple[object, ...]:
    x, y, vx, vy = world.vehicle.state()
    return (world.time, x, y, vx, vy, world.vehicle.body.angle, world.vehicle.depth,
            tuple((c.x, c.y, tuple(c.p)) for c in world.sensor.contacts), world.reward,
            world.visits.count, world.x, world.y, world.true_x, world.true_y)


@pytest.mark.parametrize("params", [PARAMS, FAMILY, HARBOUR, SIDE_SCAN, DRIFT],
                         ids=["current", "family", "obstacles", "side_scan", "drift"])
def test_world_copied_mid_episode_steps_on_like_the_original(params: dict[str, object]) -> None:
    task = make_task(params)
    world = task.world(9)
    runner = build_runner(task.manual_tree, leaf_factory(world), "fast")
    spt = world.params.steps_per_tick
    for _ in range(120):
        world.sense()
        runner.tick()
        world.step_physics(spt)
    twin = world.copy()
    assert twin.space is not world.space and twin.vehicle.body is not world.vehicle.body
    assert _state(twin) == _state(world)
    for i in range(150):
        for w in (world, twin):
            w.sense()
            w.step_physics(spt)
        assert _state(twin) == _state(world), f"tick {i} after the copy differs"
    assert twin.info() == world.info()


def test_copy_is_independent() -> None:
    task = make_task({})
    world = task.world(3)
    twin = world.copy()
    twin.step_physics(50)
    assert world.steps == 0 and twin.steps == 50
    assert world.vehicle.state() != twin.vehicle.state()  # it drifted in the copy only


@pytest.mark.parametrize("seed", [100000, 100001, 100002, 100005])  # 100005: the harbour meets a pier
@pytest.mark.parametrize("params", [PARAMS, FAMILY, HARBOUR, DRIFT, SIDE_SCAN, BOTH],
                         ids=["current", "family", "obstacles", "drift", "side_scan",
                              "drift+side_scan"])
def test_fast_and_py_trees_runtimes_give_identical_episodes(seed: int,
                                                            params: dict[str, object]) -> None:
    fast, rf = _trace(seed, "fast", params)
    ref, rp = _trace(seed, "py_trees", params)
    assert rf == rp
    assert fast == ref


def test_fast_and_py_trees_agree_on_activated_nodes_and_info() -> None:
    task = make_task({})
    a = task.episode(task.manual_tree, 100003, runtime="fast")
    b = task.episode(task.manual_tree, 100003, runtime="py_trees")
    assert a == b


_CHILD = """
import json
from marine_sim.task import make_task
task = make_task({})
r = task.episode(task.manual_tree, 100004)
print(json.dumps([r.reward, r.info["distance"], sorted(r.activated)]))
"""


def test_results_do_not_depend_on_the_process_hash_seed() -> None:
    outs = []
    for hash_seed in ("1", "12345"):
        env = {**os.environ, "PYTHONHASHSEED": hash_seed}
        done = subprocess.run([sys.executable, "-c", _CHILD], env=env, capture_output=True,
                              text=True, check=True, timeout=120)
        outs.append(json.loads(done.stdout))
    assert outs[0] == outs[1]


def test_reading_the_body_mid_episode_sees_the_vehicle_and_changes_nothing() -> None:
    """Without obstacles the vehicle holds its state between ticks and writes it into the
    pymunk body only when the body is read (Vehicle.body): a read sees where the vehicle is,
    and reading every tick or never gives the same episode."""
    task = make_task(FAMILY)
    read, unread = task.world(4), task.world(4)
    assert read.alone
    runners = [build_runner(task.manual_tree, leaf_factory(w), "fast") for w in (read, unread)]
    spt = read.params.steps_per_tick
    for i in range(200):
        for w, runner in zip((read, unread), runners, strict=True):
            w.sense()
            runner.tick()
            w.step_physics(spt)
        v = read.vehicle
        held = v.position(), v.state()
        body = v.body
        assert (tuple(body.position), (*body.position, *body.velocity)) == held, i
        assert v.position() == held[0] and v.state() == held[1]
    assert _state(read) == _state(unread)
    assert tuple(unread.vehicle.body.position) == tuple(read.vehicle.body.position)
    assert read.info() == unread.info()
