"""The evaluator runs each episode with Python's cyclic garbage collector paused and puts
it back as it found it, whatever the episode does (evaluator.collector_paused)."""

from __future__ import annotations

import gc
from collections.abc import Iterator, Mapping

import pytest

from bt_search.evaluation.evaluator import run_episodes, task_spec
from bt_search.tasks import registry
from bt_search.tasks.base import EpisodeResult
from bt_search.tasks.multiplication import MultiplicationTask
from bt_search.tree.model import Kind, Tree

SEEN: list[bool] = []


class WatchedTask(MultiplicationTask):
    """Multiplication that notes whether the collector was on during each episode; a tree
    using action 3 raises."""

    def episode(self, tree: Tree, seed: int = 0, runtime: str = "fast") -> EpisodeResult:
        SEEN.append(gc.isenabled())
        if "3" in tree.leaf_names(Kind.ACTION):
            raise RuntimeError("simulator exploded")
        return super().episode(tree, seed, runtime)


def make_watched(params: Mapping[str, object]) -> WatchedTask:
    return WatchedTask()


registry.register("gc-watched", f"{__name__}:make_watched")
SPEC = task_spec("gc-watched", {})


@pytest.fixture(autouse=True)
def _collector_on() -> Iterator[None]:
    SEEN.clear()
    gc.enable()
    yield
    gc.enable()


def test_each_episode_runs_with_the_collector_paused_and_it_is_back_after() -> None:
    out = run_episodes(SPEC, "? ( -> ( (0) [0] ) )", [1, 2, 3])
    assert not out["failed"] and len(out["rewards"]) == 3
    assert SEEN == [False, False, False]
    assert gc.isenabled()


def test_an_episode_that_raises_leaves_the_collector_on() -> None:
    out = run_episodes(SPEC, "? ( -> ( [3] ) )", [1, 2])
    assert out["failed"] and "simulator exploded" in out["error"]
    assert SEEN == [False] and gc.isenabled()


def test_a_collector_the_caller_turned_off_stays_off() -> None:
    gc.disable()
    run_episodes(SPEC, "? ( -> ( (0) [0] ) )", [1])
    assert SEEN == [False] and not gc.isenabled()
