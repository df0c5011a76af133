"""Racing (``learning.race_episodes``): an evaluation clearly below the best stops early; the
run stays deterministic (serial, parallel, resumed), never races what it must score in full,
and is off by default."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

from bt_search import api
from bt_search.errors import ScenarioError
from bt_search.evaluation.evaluator import Evaluation, Evaluator, training_seeds
from bt_search.evaluation.racing import stops
from bt_search.io.scenario_files import scenario_path
from bt_search.search.settings import LearningConfig, learning_from_mapping

SMALL = dict(rounds=6, samples_per_round=30, episodes_per_evaluation=4, batch_size=4,
             sa_iterations=20, validation_episodes=0, initial_mcdags_rounds=2,
             race_episodes=2, max_evaluations=100)
"""A short run on the default marine family (stochastic worlds: the race has work to do)."""


def test_the_rule_stops_only_a_tree_clearly_below_the_best_at_its_checkpoint() -> None:
    race = (3, 2.0, 10.0)
    assert stops(race, [1.0, 2.0, 3.0])  # mean 2 + 2 * 0.58 < 10
    assert not stops(race, [1.0, 2.0])  # not yet at the checkpoint
    assert not stops(race, [1.0, 2.0, 3.0, 4.0])  # past it: it has passed the race
    assert not stops(race, [9.0, 10.0, 11.0])  # mean 10: not below
    assert not stops((3, 2.0, 9.0), [6.0, 8.0, 10.0])  # 8 + 2 * 1.15 = 10.3 >= 9
    assert stops((3, 0.0, 9.0), [6.0, 8.0, 10.0])  # no margin: the mean alone
    assert not stops((3, 2.0, -math.inf), [0.0, 0.0, 0.0])  # no best yet
    assert not stops(None, [0.0, 0.0, 0.0])


def test_race_episodes_must_be_fewer_than_the_episodes_of_an_evaluation() -> None:
    assert LearningConfig().race_episodes == 0  # off by default: every episode is played
    assert learning_from_mapping({"race_episodes": 3, "episodes_per_evaluation": 8}
                                 ).race_episodes == 3
    with pytest.raises(ScenarioError, match=r"learning\.race_episodes: expected 0 \(off\) or "
                       r"fewer than episodes_per_evaluation \(4\), got 4"):
        learning_from_mapping({"race_episodes": 4})
    with pytest.raises(ScenarioError, match=r"learning\.race_sigmas"):
        learning_from_mapping({"race_sigmas": -1})


def _evaluator() -> Evaluator:
    sc = api.as_scenario("marine")
    return Evaluator(sc.task_id, sc.task_params, training_seeds(1, 4))


def test_a_raced_evaluation_plays_its_first_episodes_and_a_full_request_plays_them_all() -> None:
    ev = _evaluator()
    tree = "? ( -> ( [coverage] ) )"
    raced = ev.evaluate_many([tree], race=(2, 2.0, 1e9))[0]
    assert raced.raced and len(raced.rewards) == 2
    assert raced.reward == pytest.approx(sum(raced.rewards) / 2)
    assert raced.to_record()["raced"] is True
    assert Evaluation.from_record(raced.to_record()) == Evaluation(
        raced.tree, raced.reward, raced.rewards, raced.reconstructed, block=0, raced=True)
    # a raced request is served from the cache; a full one plays every episode, once
    assert ev.evaluate_many([tree], race=(2, 2.0, 1e9))[0] is raced
    full = ev.evaluate_many([tree])[0]
    assert not full.raced and len(full.rewards) == 4 and full.rewards[:2] == raced.rewards
    assert "raced" not in full.to_record()
    assert ev.evaluate_many([tree])[0] is full and ev.cache[tree] is full
    assert (ev.distinct, ev.raced, ev.episodes) == (2, 1, 6)
    # a tree that is not below the threshold plays on
    other = ev.evaluate_many(["? ( -> ( [random_walk] ) )"], race=(2, 2.0, -1e9))[0]
    assert not other.raced and len(other.rewards) == 4


def test_a_resumed_log_replays_a_tree_raced_then_scored_in_full_in_order() -> None:
    ev = _evaluator()
    tree = "? ( -> ( [coverage] ) )"
    raced = Evaluation(tree, 1.0, (1.0, 1.0), tree, raced=True)
    full = Evaluation(tree, 2.0, (1.0, 1.0, 3.0, 3.0), tree)
    ev.preload([raced, full])
    assert ev.evaluate_many([tree], race=(2, 2.0, 1e9))[0] is raced
    assert ev.evaluate_many([tree])[0] is full  # replayed, not played
    assert ev.distinct == 2 and not ev._replay


def _records(folder: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in (folder / "progress.jsonl").read_text().splitlines()]


def _files(folder: Path) -> tuple[bytes, str]:
    return (folder / "progress.jsonl").read_bytes(), (folder / "best.json").read_text()


def test_a_raced_run_is_the_same_serial_parallel_and_resumed(tmp_path: Path) -> None:
    marine = scenario_path("marine")
    serial = api.learn(marine, out=tmp_path / "serial", seed=2, **SMALL)
    api.learn(marine, out=tmp_path / "par", seed=2, executor="process", workers=2, **SMALL)
    api.learn(marine, out=tmp_path / "ext", seed=2, **{**SMALL, "max_evaluations": 45})
    api.resume(tmp_path / "ext", max_evaluations=100)
    assert _files(tmp_path / "serial") == _files(tmp_path / "par") == _files(tmp_path / "ext")
    records = _records(tmp_path / "serial")
    raced = [r for r in records if r.get("raced")]
    assert raced, "the short run raced no evaluation: the test no longer tests racing"
    for r in records:  # a raced tree played 2 episodes and stayed below the best
        if r.get("raced"):
            assert len(r["rewards"]) == 2 and r["reward"] < r["best_reward"]
            assert r["phase"] not in ("rescore", "reference")
        else:
            assert len(r["rewards"]) == 4
    assert serial.raced == len(raced)
    assert json.loads((tmp_path / "serial" / "best.json").read_text())["raced"] == len(raced)


def test_without_racing_no_evaluation_is_raced_and_best_json_has_no_raced_key(
        tmp_path: Path) -> None:
    result = api.learn(scenario_path("marine"), out=tmp_path / "off", seed=2,
                       **{**SMALL, "race_episodes": 0, "max_evaluations": 30})
    assert result.raced is None
    assert all("raced" not in r and len(r["rewards"]) == 4
               for r in _records(tmp_path / "off"))
    assert "raced" not in json.loads((tmp_path / "off" / "best.json").read_text())
