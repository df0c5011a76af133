"""Rotating training worlds (``learning.rotate_worlds``): a fresh set of training worlds every
N rounds, the incumbent carried across by evaluating it on the new set, the final choice's
shortlist from the rounds' bests, resume and executors unchanged in what they give."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from bt_search import api
from bt_search.errors import ScenarioError
from bt_search.evaluation.evaluator import Evaluation, training_seeds
from bt_search.io.scenario_files import scenario_path
from bt_search.scenario.loader import Scenario, load_scenario, scenario_from_text
from bt_search.search.learner import Learner
from bt_search.search.methods import METHODS
from bt_search.search.settings import LearningConfig, learning_from_mapping
from bt_search.search.worlds import TrainingWorlds

SMALL = dict(rounds=4, samples_per_round=12, episodes_per_evaluation=2, batch_size=4,
             sa_iterations=10, validation_episodes=0)


def marine(seed: int = 5, **learning: Any) -> Scenario:
    sc = load_scenario(scenario_path("marine")).with_seed(seed)
    return sc.with_learning(sc.learning.replace(**{**SMALL, **learning}))


def run(sc: Scenario) -> tuple[Learner, list[dict[str, Any]]]:
    records: list[dict[str, Any]] = []
    learner = Learner(sc, on_evaluation=records.append)
    learner.run()
    return learner, records


def test_set_zero_is_the_fixed_runs_set_and_later_sets_differ() -> None:
    assert training_seeds(3, 8, 0) == training_seeds(3, 8)
    sets = [set(training_seeds(3, 8, b)) for b in range(4)]
    assert all(len(s) == 8 for s in sets)
    assert all(not (a & b) for i, a in enumerate(sets) for b in sets[i + 1:])


def test_each_round_evaluates_on_its_own_worlds_and_the_incumbent_is_rescored() -> None:
    learner, records = run(marine(rotate_worlds=1))
    rounds = sorted({r["round"] for r in records})
    assert rounds == [1, 2, 3, 4]
    for r in records:  # round i on set i - 1, the block in the log
        assert r.get("block", 0) == r["round"] - 1
    # every later round starts by evaluating the incumbent on its worlds, first
    for i in (2, 3, 4):
        first = next(r for r in records if r["round"] == i)
        assert first["phase"] == "rescore"
    assert len(learner.worlds.evaluators) == 4
    assert learner.worlds.seeds == tuple(s for b in range(4) for s in training_seeds(5, 2, b))
    # the incumbent's reward is its reward on the last set, and nothing evaluated there
    # since the rescore beat it
    last = learner.worlds.evaluator(3).cache
    assert learner.best_tree in last
    assert learner.best_reward == last[learner.best_tree].reward
    searched = [r["reward"] for r in records if r["round"] == 4 and r["phase"] != "rescore"]
    assert learner.best_reward >= max(searched)
    rescored = [r for r in records if r["round"] == 4 and r["phase"] == "rescore"]
    assert 1 <= len(rescored) <= 2 + 4 + 1


def test_every_two_rounds_and_zero_means_one_set() -> None:
    _, records = run(marine(rotate_worlds=2))
    assert {r.get("block", 0) for r in records if r["round"] in (1, 2)} == {0}
    assert {r.get("block", 0) for r in records if r["round"] in (3, 4)} == {1}
    learner, records = run(marine(rotate_worlds=0))
    assert {r.get("block", 0) for r in records} == {0}
    assert not any(r["phase"] == "rescore" for r in records)
    assert len(learner.worlds.evaluators) == 1


def test_promising_trusts_only_later_sets_and_ranks_confirmed_trees_first() -> None:
    cfg = LearningConfig(rotate_worlds=1, episodes_per_evaluation=2)
    worlds = TrainingWorlds("multiplication", {}, 0, cfg, None, "fast")
    rewards = {0: {"a": 5.0, "b": 9.0, "d": 1.0}, 1: {"b": 2.0, "c": 7.0, "d": 4.0},
               2: {"d": 6.0}}
    for block, trees in rewards.items():
        ev = worlds.evaluator(block)
        for t, r in trees.items():
            ev.cache[t] = Evaluation(t, r, (r, r), t, block=block)
    # b's 9 on the set that picked it does not count: its later mean is 2; d's is 5
    assert worlds.confirmed("b") == (2.0, 1)
    assert worlds.confirmed("d") == (5.0, 2)
    assert worlds.confirmed("c") == (7.0, 0)
    assert worlds.confirmed("zz") == (-float("inf"), 0)
    order = ["a", "b", "c", "d", "zz"]
    assert worlds.promising(order, 10) == ["d", "b", "c", "a"]
    assert [e.tree for e in worlds.shortlist(3, order)] == ["d", "b", "c"]
    assert worlds.lookup("b").block == 1  # type: ignore[union-attr]
    fixed = TrainingWorlds("multiplication", {}, 0, LearningConfig(), None, "fast")
    fixed.evaluator(0).cache.update({t: Evaluation(t, r, (r,), t) for t, r in
                                     (("x", 1.0), ("y", 3.0), ("z", 2.0))})
    assert [e.tree for e in fixed.shortlist(2, ["x"])] == ["y", "z"]  # by training reward


def test_every_method_takes_rotation() -> None:
    for method in METHODS:  # the GP methods too: their population is re-scored
        assert learning_from_mapping({"method": method, "rotate_worlds": 3}).rotate_worlds == 3
    with pytest.raises(ScenarioError, match=r"learning\.rotate_worlds: expected"):
        learning_from_mapping({"method": "gp", "rotate_worlds": -1})
    # a marine scenario that leaves rotate_worlds out gets the task's 1, with GP too
    assert scenario_from_text("name: m\ntask: marine\nlearning: {method: gp}\n"
                              ).learning.rotate_worlds == 1


def test_serial_process_and_resume_give_the_same_rotating_run(tmp_path: Path) -> None:
    sc = marine(rotate_worlds=1, validation_episodes=2, validation_candidates=3)
    ref = api.learn(sc, out=tmp_path / "serial")
    par = api.learn(sc, out=tmp_path / "process", executor="process", workers=2)
    assert par.tree == ref.tree and par.validation_reward == ref.validation_reward
    log = (tmp_path / "serial" / "progress.jsonl").read_text().splitlines()
    assert log == (tmp_path / "process" / "progress.jsonl").read_text().splitlines()
    # a run stopped part-way (in round 3) and resumed to the full budget ends the same
    cut = next(k for k, line in enumerate(log) if json.loads(line)["round"] == 3) + 2
    part = tmp_path / "part"
    api.learn(sc, out=part, max_evaluations=cut)
    resumed = api.resume(part, max_evaluations=10**6)
    assert resumed.tree == ref.tree
    assert (part / "progress.jsonl").read_text().splitlines() == log
    best = json.loads((tmp_path / "serial" / "best.json").read_text())
    assert len(best["training_seeds"]) == 8  # 4 sets of 2 worlds
    assert len(best["validation_candidates"]) == 3
