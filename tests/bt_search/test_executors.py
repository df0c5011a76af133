"""Every executor gives the identical search: serial, process pool, Dask and Ray (real local
clusters started here), with several evaluations in flight."""

from __future__ import annotations

import importlib.util
from typing import Any

import pytest

from bt_search.evaluation.executors import make_executor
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
