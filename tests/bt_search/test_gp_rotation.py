"""The GP methods on rotating training worlds (``rotate_worlds``): at each change of set the
whole population is re-evaluated on the new worlds (in the budget, logged as ``rescore``)
and its fitness and best replaced, so selection never compares fitness from two sets; a
budget that ends part-way keeps only the re-scored individuals; runs stay deterministic
across executors and resume."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from bt_search import api
from bt_search.evaluation.evaluator import Evaluation, Evaluator, training_seeds
from bt_search.scenario.loader import Scenario, scenario_from_text
from bt_search.search.gp import GeneticSearch, GpParameters
from bt_search.search.gp_methods import free_operators
from bt_search.search.gp_operators import Alphabet
from bt_search.search.learner import Learner

TINY_MARINE = """\
name: marine-gp-rotating
task: marine
seed: 5
task_params: {duration_s: 240}
learning: {method: METHOD, rounds: 3, samples_per_round: 6, episodes_per_evaluation: 2,
           rotate_worlds: 1, gp_population: 6, gp_mutation_offspring: 1, batch_size: 4,
           validation_episodes: 0}
"""


def tiny(method: str = "gp") -> Scenario:
    return scenario_from_text(TINY_MARINE.replace("METHOD", method))


def population(seed: int = 0) -> GeneticSearch:
    params = GpParameters(population=8)
    ops = free_operators(Alphabet(("0", "1", "2"), ("a", "b"), True, 40), params)
    gp = GeneticSearch(ops, params, np.random.default_rng(seed))
    gp.step(lambda texts: [Evaluation(t, 1.0, (1.0,), t) for t in texts], 3)
    assert len(gp.population) == 8
    return gp


def test_rescore_replaces_fitness_and_best_and_draws_nothing() -> None:
    gp = population()
    gp.best_tree, gp.best_reward = "stale", 99.0  # judged on the old worlds
    new = {str(t): float(k) for k, t in enumerate(reversed(gp.population))}  # first is best
    asked: list[list[str]] = []

    def evaluate(texts: Sequence[str]) -> list[Evaluation]:
        asked.append(list(texts))
        return [Evaluation(t, new[t], (new[t],), t) for t in texts]

    state = gp.rng.bit_generator.state
    trees = list(gp.population)
    assert gp.rescore(evaluate, 3) == 8
    assert [len(a) for a in asked] == [3, 3, 2]  # in order, batch at a time
    assert gp.population == trees
    assert gp.fitness == [new[str(t)] for t in trees]
    assert (gp.best_tree, gp.best_reward) == (str(trees[0]), 7.0)  # lower than the stale 99
    assert gp.rng.bit_generator.state == state


def test_a_budget_cut_mid_rescore_keeps_only_the_rescored() -> None:
    gp = population()
    trees = list(gp.population)
    calls = 0

    def evaluate(texts: Sequence[str]) -> list[Evaluation]:  # room for 5 more
        nonlocal calls
        calls += 1
        room = max(0, 5 - 3 * (calls - 1))
        return [Evaluation(t, 2.0 + k, (2.0,), t) for k, t in enumerate(texts[:room])]

    assert gp.rescore(evaluate, 3) == 5
    assert gp.population == trees[:5]
    assert gp.fitness == [2.0, 3.0, 4.0, 2.0, 3.0]
    assert (gp.best_tree, gp.best_reward) == (str(trees[2]), 4.0)
    assert gp.rescore(lambda texts: [], 3) == 0  # nothing left: an empty population
    assert (gp.population, gp.fitness, gp.best_tree) == ([], [], None)


class Watching(Learner):
    """Records the population just after each change of set."""

    def __init__(self, scenario: Scenario, records: list[dict[str, Any]]):
        super().__init__(scenario, on_evaluation=records.append)
        self.changes: list[dict[str, Any]] = []

    def _rotate(self, block: int, genetic: GeneticSearch | None = None) -> None:
        assert genetic is not None  # every change of set follows a GP round
        before = dict(zip(map(str, genetic.population), genetic.fitness, strict=True))
        super()._rotate(block, genetic)
        self.changes.append({"block": block, "before": before, "count": self.count,
                             "trees": [str(t) for t in genetic.population],
                             "fitness": list(genetic.fitness),
                             "best": (genetic.best_tree, genetic.best_reward),
                             "incumbent": (self.best_tree, self.best_reward)})


@pytest.mark.parametrize("method", ["gp", "gp-structured"])
def test_each_change_of_set_rescores_the_whole_population(method: str) -> None:
    sc = tiny(method)
    records: list[dict[str, Any]] = []
    learner = Watching(sc, records)
    result = learner.run()
    assert result.stopped == "rounds"
    assert [c["block"] for c in learner.changes] == [1, 2]
    changed = 0
    for c in learner.changes:
        block = c["block"]
        assert c["trees"] == list(c["before"])  # the same individuals, in order
        # the new fitness is each tree's reward on the new worlds, recomputed independently
        fresh = Evaluator(sc.task_id, sc.task_params, training_seeds(sc.seed, 2, block),
                          block=block).evaluate_many(c["trees"])
        assert c["fitness"] == [ev.reward for ev in fresh]
        best = max(range(len(c["fitness"])), key=lambda k: (c["fitness"][k], -k))
        assert c["best"] == (c["trees"][best], c["fitness"][best])
        changed += sum(f != c["before"][t] for t, f in zip(c["trees"], c["fitness"], strict=True))
        # each evaluation at the change is a logged, distinct re-score on the new set
        at_change = [r for r in records if r["round"] == block + 1 and r["phase"] == "rescore"]
        assert {r["tree"] for r in at_change} >= set(c["trees"])
        assert all(r.get("block", 0) == block for r in at_change)
        assert c["count"] == max(r["evaluation"] for r in at_change)
        # the run's incumbent is still the most promising tracked candidate (as for the
        # other methods), at its reward on the new set: the population's re-score sets nothing
        tree, reward = c["incumbent"]
        assert tree in learner.candidates
        assert reward == learner.worlds.evaluator(block).cache[tree].reward
    assert changed  # the worlds matter: the test would see a population left unrescored


def test_serial_process_and_resume_give_the_same_gp_run(tmp_path: Path) -> None:
    sc = tiny()
    ref = api.learn(sc, out=tmp_path / "serial")
    again = api.learn(sc, out=tmp_path / "again")
    par = api.learn(sc, out=tmp_path / "process", executor="process", workers=2)
    log = (tmp_path / "serial" / "progress.jsonl").read_text().splitlines()
    for other in ("again", "process"):
        assert (tmp_path / other / "progress.jsonl").read_text().splitlines() == log
    assert again.tree == par.tree == ref.tree
    # stopped in the middle of round 2's re-score of the population, then resumed
    rescored = [k for k, line in enumerate(log) if json.loads(line)["round"] == 2
                and json.loads(line)["phase"] == "rescore"]
    assert len(rescored) >= 4
    cut = json.loads(log[rescored[2]])["evaluation"]
    part = tmp_path / "part"
    stopped = api.learn(sc, out=part, max_evaluations=cut)
    assert stopped.tree is not None  # a valid answer from the re-scored incumbent
    assert (part / "progress.jsonl").read_text().splitlines() == log[:cut]
    resumed = api.resume(part, max_evaluations=10**6)
    assert resumed.tree == ref.tree
    assert (part / "progress.jsonl").read_text().splitlines() == log
