"""Every executor gives the identical search: serial, process pool, Dask and Ray (real local
clusters started here), with several evaluations in flight."""

from __future__ import annotations

import importlib.util
import sys
import time
from collections.abc import Callable
from concurrent.futures import Executor, Future
from typing import Any

import pytest

from bt_search.errors import UserInputError
from bt_search.evaluation.evaluator import Evaluator
from bt_search.evaluation.executors import cancel, make_executor
from bt_search.scenario.loader import scenario_from_text
from bt_search.search.learner import Learner

SCENARIO = """
name: exec
task: multiplication
seed: 11
learning: {method: mcdags-sa, max_evaluations: 240, samples_per_round: 60, batch_size: 5,
           initial_mcdags_rounds: 2, sa_iterations: 40}
"""


def learn(kind: str, workers: int) -> tuple[str | None, list[dict[str, Any]]]:
    sc = scenario_from_text(SCENARIO)
    records: list[dict[str, Any]] = []
    with make_executor(kind, workers) as ex:
        result = Learner(sc, executor=ex, on_evaluation=records.append).run()
    return result.best_tree, records


@pytest.fixture(scope="module")
def serial() -> tuple[str | None, list[dict[str, Any]]]:
    return learn("serial", 1)


@pytest.mark.parametrize(("kind", "extra"), [("process", None), ("dask", "distributed"),
                                             ("ray", "ray")])
def test_executor_gives_the_serial_result(kind: str, extra: str | None,
                                          serial: tuple[str | None, list[dict[str, Any]]]) -> None:
    if extra and importlib.util.find_spec(extra) is None:
        pytest.fail(f"{extra} is not installed: .ci/run installs the test extra with it")
    best, records = learn(kind, 2)
    assert best == serial[0]
    assert records == serial[1]
    assert len(records) == 240


def test_batch_size_one_is_the_serial_algorithm() -> None:
    sc = scenario_from_text(SCENARIO.replace("batch_size: 5", "batch_size: 1"))
    a: list[dict[str, Any]] = []
    b: list[dict[str, Any]] = []
    Learner(sc, on_evaluation=a.append).run()
    with make_executor("process", 2) as ex:
        Learner(sc, executor=ex, on_evaluation=b.append).run()
    assert a == b


# --- timeouts: refused where they cannot be enforced, cancelled where they fire ---------------
def test_serial_refuses_a_timeout_it_cannot_enforce() -> None:
    with make_executor("serial") as ex:
        assert ex is None
    with pytest.raises(UserInputError, match="executor 'serial' cannot stop an evaluation"):
        with make_executor("serial", timeout=5.0):
            pass  # pragma: no cover


class NeverDone(Executor):
    """Futures that never finish: every evaluation hangs."""

    def __init__(self) -> None:
        self.futures: list[Future[Any]] = []

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        fut: Future[Any] = Future()
        self.futures.append(fut)
        return fut


def test_the_evaluator_cancels_what_timed_out() -> None:
    ex = NeverDone()
    ev = Evaluator("multiplication", {}, [0], ex, timeout=0.1)
    results = ev.evaluate_many(["? ( -> ( [0] ) )", "? ( -> ( [1] ) )"])
    assert all(r.failed and "TimeoutError" in str(r.error) for r in results)
    assert len(ex.futures) == 2 and all(f.cancelled() for f in ex.futures)


def nap(seconds: float) -> float:
    time.sleep(seconds)
    return seconds


def test_ray_kills_a_timed_out_task_and_its_worker_is_free_again() -> None:
    import ray.cloudpickle

    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers lack tests/
    with make_executor("ray", 1) as ex:
        assert ex is not None
        assert ex.submit(nap, 0.0).result(timeout=60) == 0.0  # the one worker is up
        hung = ex.submit(nap, 120.0)
        with pytest.raises(TimeoutError):
            hung.result(timeout=1.0)
        cancel(ex, hung)
        started = time.monotonic()
        assert ex.submit(nap, 0.0).result(timeout=30) == 0.0  # not stuck behind the nap
        assert time.monotonic() - started < 30


def test_dask_releases_a_timed_out_task() -> None:
    import distributed

    with make_executor("dask", 1) as ex:
        assert ex is not None
        client = distributed.get_client()
        hung = ex.submit(time.sleep, 120.0)
        with pytest.raises(TimeoutError):
            hung.result(timeout=1.0)
        cancel(ex, hung)
        deadline = time.monotonic() + 10
        while client.run_on_scheduler(tasks_on_scheduler) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert client.run_on_scheduler(tasks_on_scheduler) == 0


def tasks_on_scheduler(dask_scheduler: Any) -> int:
    return len(dask_scheduler.tasks)
