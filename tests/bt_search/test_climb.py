"""Hill climbing with small guarded rules, alone and between the learner's rounds."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from bt_search.evaluation.evaluator import Evaluator
from bt_search.grammar.core import make_grammar
from bt_search.scenario.loader import load_scenario
from bt_search.search.climb import climb, small_rules
from bt_search.search.learner import Learner
from bt_search.tasks.multiplication import MultiplicationTask
from bt_search.tree.model import Kind, parse, split_subtrees

MULT = MultiplicationTask()
ROOT = Path(__file__).resolve().parents[2]
# A 0.875 basin of the multiplication task: only `(2) (3) [6]` in front of `(2) [2]` helps.
BASIN = "? ( -> ( (0) [0] ) -> ( (2) [2] ) -> ( (3) [3] ) -> ( ! ( (2) ) [1] ) )"


def counting(ev: Evaluator, reached: list[int] | None = None) -> tuple[Any, Any]:
    """An evaluate/spent pair counting distinct trees; ``reached`` gets the count at the
    first tree scoring 1.0."""
    seen: set[str] = set()

    def evaluate(texts: list[str]) -> list[Any]:
        out = ev.evaluate_many(texts)
        for text, e in zip(texts, out, strict=True):
            seen.add(text)
            if reached is not None and not reached and e.reward == 1.0:
                reached.append(len(seen))
        return out

    return evaluate, lambda: len(seen)


def test_small_rules_are_guarded_rules_the_grammar_derives() -> None:
    structured = small_rules(make_grammar("structured", MULT.groups, None), 2)
    # 7 catch-alls, 4 x 2 signs x 7 one-literal rules, 6 pairs x 4 signs x 7 two-literal rules
    assert len(structured) == 7 + 56 + 168 == len(set(structured))
    for rule in structured:
        assert rule.kind is Kind.SEQUENCE
        assert rule.children[-1].kind is Kind.ACTION
        assert len(rule.leaf_names(Kind.ACTION)) == 1
        assert len(rule.leaf_names(Kind.CONDITION)) == len(rule.children) - 1 <= 2
    # the simplified grammar has no negation and no one-child sequence
    simple = small_rules(make_grammar("no_structure", MULT.groups, None), 2)
    assert len(simple) == 28 + 42
    assert all("!" not in str(r) and len(r.children) >= 2 for r in simple)
    assert parse("-> ( (2) (3) [6] )") in simple and parse("-> ( (3) (2) [6] )") not in simple


def test_climbing_leaves_a_basin_by_the_one_insertion_that_helps() -> None:
    ev = Evaluator("multiplication", {}, [0])
    rules = small_rules(make_grammar("structured", MULT.groups, None), 2)
    for seed in range(3):
        reached: list[int] = []
        evaluate, spent = counting(ev, reached)
        result = climb(ev.evaluate(BASIN), rules, evaluate, np.random.default_rng(seed),
                       budget=5000, spent=spent, min_subtrees=2)
        assert result.best_reward == 1.0
        subs = [str(s) for s in split_subtrees(parse(result.best_tree))]
        assert subs.index("-> ( (2) (3) [6] )") < subs.index("-> ( (2) [2] )")
        # within one pass over the basin's neighbours: insertions at 5 places of the rules
        # not in it (its 4 subtrees are small rules) and 4 removals
        assert reached[0] <= 5 * (len(rules) - 4) + 4
        # then every neighbour of the optimum (6 places, 5 rules in it, 5 removals) is tried
        assert result.local_optimum
        assert result.evaluations <= reached[0] + 6 * (len(rules) - 5) + 5


def test_at_a_local_optimum_every_neighbour_is_tried_once() -> None:
    ev = Evaluator("multiplication", {}, [0])
    rules = small_rules(make_grammar("structured", MULT.groups, None), 1)
    best = str(MULT.optimal_tree())
    evaluate, spent = counting(ev)
    result = climb(ev.evaluate(best), rules, evaluate, np.random.default_rng(0), budget=10**6,
                   spent=spent, min_subtrees=2)
    assert result.local_optimum and result.best_tree == best
    # 6 places for each rule not in the tree (4 of its 5 are one-literal rules), 5 removals
    assert result.evaluations == 6 * (len(rules) - 4) + 5


@pytest.mark.parametrize("batch", [1, 7])
def test_the_budget_and_the_seed_decide_the_climb(batch: int) -> None:
    ev = Evaluator("multiplication", {}, [0])
    rules = small_rules(make_grammar("structured", MULT.groups, None), 2)
    start = ev.evaluate("? ( -> ( (0) [0] ) -> ( [1] ) )")
    runs = []
    for _ in range(2):
        evaluate, spent = counting(Evaluator("multiplication", {}, [0]))
        runs.append(climb(start, rules, evaluate, np.random.default_rng(4), budget=300,
                          spent=spent, min_subtrees=2, batch=batch))
    assert runs[0] == runs[1]
    assert 300 <= runs[0].evaluations < 300 + batch
    assert runs[0].best_reward > start.reward


def scenario(**learning: Any) -> Any:
    sc = load_scenario(ROOT / "scenarios" / "multiplication.yaml").with_seed(3)
    return sc.with_learning(sc.learning.replace(**learning))


def test_the_learner_climbs_between_rounds_only_when_asked() -> None:
    phases: dict[int, list[str]] = {}
    for literals in (0, 2):
        records: list[dict[str, Any]] = []
        sc = scenario(method="mcdags", climb_literals=literals, max_evaluations=1500,
                      rounds=1000, samples_per_round=300, climb_evaluations=400)
        Learner(sc, on_evaluation=records.append).run()
        phases[literals] = [r["phase"] for r in records]
        climbs = [r for r in records if r["phase"] == "climb"]
        if literals:
            # the first climb follows the first round, in the same round, from its best
            first = phases[literals].index("climb")
            assert {r["round"] for r in records[:first + 1]} == {1}
            assert climbs[0]["best_reward"] == max(r["reward"] for r in records[:first + 1])
        else:
            assert not climbs
    n = phases[2].index("climb")
    assert phases[0][:n] == phases[2][:n] == ["mcdags"] * n


def test_random_climb_is_random_search_with_restarted_climbs() -> None:
    records: list[dict[str, Any]] = []
    sc = scenario(method="random-climb", climb_literals=2, max_evaluations=900,
                  rounds=1000, samples_per_round=100, climb_evaluations=200)
    Learner(sc, on_evaluation=records.append).run()
    phases = [r["phase"] for r in records]
    assert set(phases) == {"random", "climb"}
    # round 1: its random trees (a few repeats are cache hits), then a climb from their best
    first = phases.index("climb")
    assert first > 90 and {r["round"] for r in records[:first]} == {1}
    round1 = [r["phase"] for r in records if r["round"] == 1]
    assert round1 == ["random"] * first + ["climb"] * (len(round1) - first)
    assert records[first]["best_reward"] >= max(r["reward"] for r in records[:first])
    assert len({r["round"] for r in records}) > 1  # the climbs are restarted each round
    records.clear()
    Learner(scenario(method="random", climb_literals=2, max_evaluations=300, rounds=1000,
                     samples_per_round=100), on_evaluation=records.append).run()
    assert {r["phase"] for r in records} == {"random"}
