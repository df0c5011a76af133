"""Failing, hanging and worker-killing evaluations: the run finishes, records the failures
and reports its best tree."""

from __future__ import annotations

import os
import time
from collections.abc import Mapping

from bt_search.evaluation.executors import make_executor
from bt_search.scenario.loader import scenario_from_text
from bt_search.search.learner import Learner
from bt_search.tasks import registry
from bt_search.tasks.base import EpisodeResult
from bt_search.tasks.multiplication import MultiplicationTask
from bt_search.tree.model import Kind, Tree

PARENT = os.getpid()


class FaultyTask(MultiplicationTask):
    """Multiplication, except that a tree using action 3 raises; with ``hang``, action 5
    sleeps for a minute; with ``kill``, action 6 ends its worker process."""

    def __init__(self, hang: bool, kill: bool, kill_once: str | None = None):
        super().__init__()
        self.hang, self.kill, self.kill_once = hang, kill, kill_once

    def episode(self, tree: Tree, seed: int = 0, runtime: str = "fast") -> EpisodeResult:
        actions = tree.leaf_names(Kind.ACTION)
        if "3" in actions:
            raise RuntimeError("simulator exploded")
        if self.hang and "5" in actions:
            time.sleep(60)
        if self.kill and "6" in actions and os.getpid() != PARENT:
            os._exit(3)
        if self.kill_once and "6" in actions and not os.path.exists(self.kill_once):
            open(self.kill_once, "w").close()
            os._exit(4)
        return super().episode(tree, seed, runtime)


def make_faulty(params: Mapping[str, object]) -> FaultyTask:
    once = params.get("kill_once")
    return FaultyTask(bool(params.get("hang")), bool(params.get("kill")),
                      str(once) if once else None)


registry.register("faulty", f"{__name__}:make_faulty")


def scenario(params: str, timeout: str = "null") -> object:
    return scenario_from_text(f"""
name: faulty
task: faulty
task_params: {params}
learning: {{method: mcdags, max_evaluations: 60, samples_per_round: 30, batch_size: 6,
           evaluation_timeout_s: {timeout}}}
""")


def test_raising_episodes_are_recorded_and_the_run_goes_on() -> None:
    records: list[dict[str, object]] = []
    learner = Learner(scenario("{}"), on_evaluation=records.append)  # type: ignore[arg-type]
    result = learner.run()
    failed = [r for r in records if r.get("failed")]
    assert failed and all("RuntimeError: simulator exploded" in str(r["error"]) for r in failed)
    assert all(r["reward"] == 0.0 and "[3]" in str(r["tree"]) for r in failed)
    assert result.best_tree is not None and "[3]" not in result.best_tree
    assert result.evaluations == 60 == len(records)


def test_hung_and_killed_workers_in_a_process_pool() -> None:
    from bt_search.evaluation.evaluator import Evaluator

    sc = scenario("{hang: true, kill: true}", "2.0")
    trees = ["? ( -> ( (0) [0] ) )", "? ( -> ( [3] ) )", "? ( -> ( [5] ) )",
             "? ( -> ( [6] ) )", "? ( -> ( [1] ) )"]
    started = time.monotonic()
    with make_executor("process", 2, timeout=2.0) as ex:
        ev = Evaluator("faulty", sc.task_params, [0], ex)  # type: ignore[attr-defined]
        good, raised, hung, killed, after = ev.evaluate_many(trees)
        records: list[dict[str, object]] = []
        result = Learner(sc, executor=ex, on_evaluation=records.append).run()  # type: ignore[arg-type]
    assert not good.failed and good.reward == 0.5
    assert raised.failed and "simulator exploded" in str(raised.error)
    assert hung.failed and "TimeoutError" in str(hung.error)
    assert killed.failed and "ProcessExpired" in str(killed.error)
    assert not after.failed and after.reward == 2 / 16  # the pool recovered
    # a whole run with all three faults finishes and reports its best tree
    assert result.evaluations == 60 and result.best_tree is not None
    assert any(r.get("failed") for r in records)
    assert "[5]" not in result.best_tree and "[6]" not in result.best_tree
    assert time.monotonic() - started < 150  # hung evaluations were killed, not waited for


def test_a_worker_that_dies_once_is_replaced_and_the_evaluation_retried(tmp_path) -> None:  # type: ignore[no-untyped-def]
    marker = tmp_path / "died"
    sc = scenario(f"{{kill_once: '{marker}'}}", "30")
    from bt_search.evaluation.evaluator import Evaluator

    with make_executor("process", 2, timeout=30) as ex:
        ev = Evaluator("faulty", sc.task_params, [0], ex)  # type: ignore[attr-defined]
        result = ev.evaluate("? ( -> ( (0) [0] ) -> ( [6] ) )")
        after = ev.evaluate("? ( -> ( [6] ) )")
    assert marker.exists()  # the first attempt killed its worker
    assert not result.failed and result.reward == 10 / 16  # the retry succeeded
    assert not after.failed  # and the pool still works
