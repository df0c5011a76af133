"""The learner (Alg. 1): methods, budget, anytime stopping, determinism, search quality."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from bt_search.errors import ScenarioError
from bt_search.experiments.search_bench import (
    format_table,
    run_to_target_trials,
    search_benchmark,
    summarise,
)
from bt_search.scenario.loader import Scenario, load_scenario
from bt_search.search.learner import Learner, is_sa_round
from bt_search.search.methods import METHODS, PAPER_METHODS
from bt_search.search.settings import learning_from_mapping
from bt_search.tree.model import parse

SCENARIO = (Path(__file__).resolve().parents[2] / "scenarios"
            / "multiplication.yaml")


def scenario(seed: int = 0, **learning: Any) -> Scenario:
    sc = load_scenario(SCENARIO).with_seed(seed)
    return sc.with_learning(sc.learning.replace(**learning))


def run(sc: Scenario) -> tuple[Any, list[dict[str, Any]]]:
    records: list[dict[str, Any]] = []
    result = Learner(sc, on_evaluation=records.append).run()
    return result, records


@pytest.mark.parametrize("method", list(METHODS))
def test_every_method_runs_end_to_end(method: str) -> None:
    result, records = run(scenario(method=method, max_evaluations=300, rounds=1000,
                                   samples_per_round=100))
    assert result.evaluations == len(records) == 300
    assert result.stopped == "budget"
    assert result.best_tree is not None
    assert result.best_reward == max(r["reward"] for r in records) > 0
    parse(result.best_tree)


def test_the_budget_is_honoured_exactly() -> None:
    for budget in (1, 137, 500):
        result, records = run(scenario(max_evaluations=budget, rounds=1000))
        assert result.evaluations == budget == len(records)
        assert len({r["tree"] for r in records}) == budget, "only distinct trees count"


def test_stopping_returns_the_best_so_far() -> None:
    sc = scenario(max_evaluations=2000, rounds=1000)
    records: list[dict[str, Any]] = []
    learner: Learner

    def on_evaluation(rec: dict[str, Any]) -> None:
        records.append(rec)
        if len(records) == 123:
            learner.stop_requested = True

    learner = Learner(sc, on_evaluation=on_evaluation)
    result = learner.run()
    assert result.stopped == "interrupted"
    assert result.evaluations == 123
    best = max(records, key=lambda r: r["reward"])  # the first record with the top reward
    assert result.best_reward == best["reward"]
    assert result.best_tree == best["tree"]


@pytest.mark.parametrize("method", ["mcdags-sa", "random", "gp"])
def test_stop_reward_ends_the_run_at_the_target_and_only_truncates_its_log(
        method: str) -> None:
    full, records = run(scenario(method=method, max_evaluations=1500, rounds=1000,
                                 samples_per_round=100))
    target = sorted({r["reward"] for r in records})[-2]  # reached, but not at once
    first = next(r["evaluation"] for r in records if r["best_reward"] >= target)
    stopped, head = run(scenario(method=method, max_evaluations=1500, rounds=1000,
                                 samples_per_round=100, stop_reward=target))
    assert stopped.stopped == "target" and full.stopped == "budget"
    assert stopped.best_reward >= target
    assert head == records[:len(head)]  # the same run, cut short
    # it ends within the batch (batch_size evaluations in flight) that reached the target
    batch = scenario().learning.batch_size
    assert first <= len(head) < first + batch


@pytest.mark.parametrize("method", ["mcdags-sa", "mcts-sa", "no-structure"])
def test_same_seed_same_result(method: str) -> None:
    a, rec_a = run(scenario(seed=5, method=method, max_evaluations=700, rounds=1000,
                            samples_per_round=200, initial_mcdags_rounds=2))
    b, rec_b = run(scenario(seed=5, method=method, max_evaluations=700, rounds=1000,
                            samples_per_round=200, initial_mcdags_rounds=2))
    assert a.best_tree == b.best_tree
    assert [(r["tree"], r["round"], r["phase"]) for r in rec_a] == \
        [(r["tree"], r["round"], r["phase"]) for r in rec_b]
    assert a.shortcuts == b.shortcuts


def test_sa_rounds_run_and_keep_the_best() -> None:
    _, records = run(scenario(max_evaluations=1200, rounds=1000, samples_per_round=200,
                              initial_mcdags_rounds=2, climb_literals=0))
    phases = {r["phase"] for r in records}
    assert {"mcdags", "sa"} <= phases
    best = [r["best_reward"] for r in records]
    assert best == sorted(best), "the best reward never decreases"


def test_a_50_round_run_has_10_initial_mcdags_rounds_then_alternates() -> None:
    expected = {i: "mcdags" if i <= 10 or i % 2 == 0 else "sa" for i in range(1, 51)}
    assert {i: "sa" if is_sa_round(i, 10) else "mcdags" for i in range(1, 51)} == expected
    assert sum(v == "mcdags" for v in expected.values()) == 30
    assert [i for i, v in expected.items() if v == "sa"] == list(range(11, 50, 2))
    rounds: list[dict[str, Any]] = []
    sc = scenario(rounds=50, samples_per_round=10, sa_iterations=10, climb_literals=0,
                  shortcut_reset=0)
    assert sc.learning.initial_mcdags_rounds == 10
    Learner(sc, on_round=rounds.append).run()
    assert {r["round"]: r["phase"] for r in rounds} == expected


def test_mcdags_beats_random_on_a_small_budget() -> None:
    """A search regression guard: MCDAGS gets well past what random derivations find."""
    result, _ = run(scenario(seed=3, method="mcdags", max_evaluations=3000, rounds=1000))
    assert result.best_reward >= 0.75  # random search: 0.625 (10 of 16 cases) at 3000


def test_retained_shortcuts_have_actions_and_are_bounded() -> None:
    sc = scenario(method="mcdags", max_evaluations=1500, rounds=1000, samples_per_round=300,
                  max_shortcuts=5, shortcut_reset=0)
    result, _ = run(sc)
    assert 0 < len(result.shortcuts) <= 5
    for text in result.shortcuts:
        assert "[" in text, f"a shortcut without an action: {text}"


def test_new_learning_settings_are_validated() -> None:
    with pytest.raises(ScenarioError, match=r"learning\.stop_reward: expected a number"):
        learning_from_mapping({"stop_reward": "high"})
    assert learning_from_mapping({"stop_reward": -2.5}).stop_reward == -2.5
    assert learning_from_mapping({}).stop_reward is None
    for key in ("max_shortcuts", "shortcut_reset"):
        with pytest.raises(ScenarioError, match=key):
            learning_from_mapping({key: -1})
        assert getattr(learning_from_mapping({key: 0}), key) == 0


def test_the_selection_rule_is_a_validated_setting_with_its_own_constant() -> None:
    assert learning_from_mapping({}).uct_constant == 0.5
    assert learning_from_mapping({"selection": "authors"}).uct_constant == 1.0
    assert learning_from_mapping({"selection": "authors", "uct_c": 0.3}).uct_constant == 0.3
    assert learning_from_mapping({}).replace(selection="authors").uct_constant == 1.0
    with pytest.raises(ScenarioError, match=r"^learning\.selection: unknown value 'author'.*"
                       r"allowed: normalized, authors, quantile$"):
        learning_from_mapping({"selection": "author"})
    with pytest.raises(ScenarioError, match=r"learning\.uct_c"):
        learning_from_mapping({"uct_c": -1})


def test_the_authors_uct_runs_deterministically_and_searches_differently() -> None:
    runs = [run(scenario(seed=2, method="mcdags", max_evaluations=400, rounds=1000,
                         samples_per_round=100, climb_literals=0, selection=sel))[1]
            for sel in ("authors", "authors", "normalized")]
    trees = [[r["tree"] for r in records] for records in runs]
    assert trees[0] == trees[1]
    assert trees[0] != trees[2]


def test_search_benchmark_rows_and_table() -> None:
    sc = scenario()
    methods = ["random", "mcdags"]
    trials = run_to_target_trials(sc, methods, [0, 1], 400, target=0.625)
    for t in trials:  # a trial stops at the evaluation that reaches the target
        assert t.reached == (t.final_reward >= 0.625)
        assert t.evaluations == (t.evaluations_to_target if t.reached else 400)
    rows = summarise(trials, methods)
    assert [r["method"] for r in rows] == methods
    for r in rows:
        mine = [t for t in trials if t.method == r["method"]]
        hits = sorted(t.evaluations for t in mine if t.final_reward >= 0.625)
        assert r["seeds"] == 2
        assert r["reached"] == len(hits)
        med = r["median_evaluations_to_target"]
        assert med == (round(sum(hits) / len(hits)) if hits else None)  # median of <= 2
        assert r["median_final_reward"] == pytest.approx(
            sum(t.final_reward for t in mine) / 2)
        assert r["mean_seconds"] >= 0
    table = format_table(rows)
    assert table.splitlines()[0].startswith("| method |")
    assert len(table.splitlines()) == 4


def test_search_benchmark_is_deterministic_across_workers() -> None:
    sc = scenario()
    serial = search_benchmark(sc, ["mcdags"], [0, 1], 500, target=0.625)
    parallel = search_benchmark(sc, ["mcdags"], [0, 1], 500, workers=2, target=0.625)
    for a, b in zip(serial, parallel, strict=True):
        assert {k: v for k, v in a.items() if k != "mean_seconds"} == \
            {k: v for k, v in b.items() if k != "mean_seconds"}


def test_the_method_table_is_the_one_the_settings_and_the_paper_list_use() -> None:
    # the paper's methods (Sec. V: MCDAGS-SA, its parts and ablations, random), written out
    assert PAPER_METHODS == ("mcdags-sa", "mcdags", "mcts-sa", "no-groups", "no-default",
                             "no-structure", "no-restarts", "random")
    for m in METHODS:
        assert learning_from_mapping({"method": m}).method == m
    with pytest.raises(ScenarioError, match=r"learning\.method"):
        learning_from_mapping({"method": "mcdag"})
    with pytest.raises(ScenarioError, match=r"learning\.backprop"):
        learning_from_mapping({"backprop": "every-node"})
    assert learning_from_mapping({"backprop": "all-ancestors"}).backprop == "all-ancestors"
