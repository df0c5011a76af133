"""profile_episode and the pymunk calls it records and replays: the parts of an episode
partition its time, the replay makes exactly the episode's steps on the same bodies and
shapes, an episode makes no spatial query once its seed's seabed has answered them, and
recording changes nothing (timings themselves are not asserted)."""

from __future__ import annotations

from pathlib import Path

import pymunk
import pytest

from bt_search.runtime.runner import build_runner
from bt_search.scenario.loader import load_scenario
from marine_sim.behaviours import leaf_factory
from marine_sim.episode import play
from marine_sim.pymunk_calls import PymunkCalls
from marine_sim.task import MarineTask, make_task
from marine_sim.world import World

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
PARTS = ("pymunk", "vehicle", "sensing", "tree", "setup")


def _family() -> MarineTask:
    task = load_scenario(SCENARIOS / "marine.yaml").task
    assert isinstance(task, MarineTask)
    return task


def _space(world: World) -> list[tuple[object, ...]]:
    """What pymunk holds: every body and shape with what a step or a query looks at."""
    bodies = [(b.body_type, tuple(b.position), b.angle, b.mass, tuple(b.velocity))
              for b in world.space.bodies]
    shapes = [(type(s).__name__, s.body is world.space.static_body, tuple(s.offset), s.radius,
               s.sensor, s.filter, tuple(s.bb)) for s in world.space.shapes]
    return bodies + sorted(shapes, key=repr)


def _count_queries(world: World) -> list[int]:
    """Count the seabed's pymunk queries from now on (its answers are kept per box)."""
    count = [0]
    seabed = world.entities.seabed
    space = seabed.space
    query = space.bb_query

    def counted(bb: pymunk.BB, f: pymunk.ShapeFilter) -> list[pymunk.Shape]:
        count[0] += 1
        return query(bb, f)

    space.bb_query = counted  # type: ignore[method-assign]
    return count


def test_profile_parts_partition_the_episode() -> None:
    task = make_task({})
    prof = task.profile_episode(task.manual_tree, 100000)
    for key in ("steps", "ticks", "seconds", "physics_clock_seconds", "sensing_clock_seconds",
                "pymunk_step_seconds", *(f"{p}_seconds" for p in PARTS)):
        assert prof[key] > 0, key
    parts = sum(prof[f"{p}_seconds"] for p in PARTS)
    assert parts <= prof["seconds"]  # the parts are timed inside the episode's clock
    again = task.profile_episode(task.manual_tree, 100000)  # the counts are deterministic
    assert {k: again[k] for k in ("steps", "ticks", "pymunk_steps", "reward")} == \
        {k: prof[k] for k in ("steps", "ticks", "pymunk_steps", "reward")}
    assert prof["pymunk_seconds"] == prof["pymunk_step_seconds"] + prof["pymunk_query_seconds"]
    assert prof["vehicle_seconds"] + prof["pymunk_step_seconds"] == pytest.approx(
        prof["physics_clock_seconds"])
    assert prof["pymunk_steps"] == prof["steps"] > 0  # every step of the episode, replayed
    assert prof["reward"] == task.episode(task.manual_tree, 100000).reward


@pytest.mark.parametrize("seed", [100000, 100003])
def test_replay_makes_the_episodes_steps_on_the_same_space(seed: int) -> None:
    task = _family()
    first = task.world(seed)
    play(first, build_runner(task.manual_tree, leaf_factory(first), "fast"))
    plain = task.world(seed)
    queries = _count_queries(plain)
    before = _space(plain)
    result = play(plain, build_runner(task.manual_tree, leaf_factory(plain), "fast"))
    assert queries[0] == 0  # the seed's first episode made them; the seabed kept the answers

    calls = PymunkCalls()
    recorded = task.world(seed)
    calls.attach(recorded)
    again = play(recorded, build_runner(task.manual_tree, leaf_factory(recorded), "fast"))
    assert (again.reward, again.info) == (result.reward, result.info)  # recording changes nothing
    assert calls.steps == plain.steps > 0 and calls.queries == 0

    fresh = task.world(seed)
    assert _space(fresh) == before  # the replay world: the same bodies and shapes
    step_seconds, query_seconds = calls.replay(fresh)
    assert step_seconds > 0 and query_seconds == 0.0
    prof = task.profile_episode(task.manual_tree, seed)
    assert (prof["pymunk_steps"], prof["pymunk_queries"]) == (calls.steps, 0)
