"""The Python API: learn, resume, evaluate; the same answers as the command line."""

from __future__ import annotations

import json
import pathlib
from collections.abc import Mapping
from typing import Any

import pytest

import bt_search
from bt_search import (
    BtSearchError,
    EpisodeResult,
    Group,
    RunResult,
    ScenarioError,
    StopSwitch,
    Tree,
    UserInputError,
    evaluate,
    learn,
    load_scenario,
    parse,
    resume,
)
from bt_search.errors import EvaluationError
from bt_search.evaluation.evaluator import held_out
from bt_search.tasks import registry
from marine_sim.task import MANUAL_TREE_TEXT

ROOT = pathlib.Path(__file__).resolve().parents[2]
MULT = str(ROOT / "scenarios" / "multiplication.yaml")
GOLDEN = ROOT / "tests" / "golden"
GOOD_TREE = "? ( -> ( (0) [0] ) -> ( [1] ) )"


def test_public_names_are_exported() -> None:
    for name in ("learn", "resume", "evaluate", "configure", "load_scenario", "parse",
                 "Learner", "LearningConfig", "Evaluator", "RunResult", "HeldOutResult",
                 "StopSwitch", "calibration", "transfer", "ablation", "register",
                 "check_task", "TaskCheckError", "RunFolderError"):
        assert name in bt_search.__all__ and hasattr(bt_search, name), name
    assert bt_search.transfer is bt_search.api.transfer
    assert bt_search.register is bt_search.tasks.registry.register
    for package in (bt_search, bt_search.tasks, bt_search.runtime):
        assert all(hasattr(package, name) for name in package.__all__), package.__name__


def test_learn_gives_the_command_line_answer_without_writing(tmp_path: pathlib.Path,
                                                             monkeypatch: pytest.MonkeyPatch
                                                             ) -> None:
    monkeypatch.chdir(tmp_path)
    result = learn(MULT, samples_per_round=100, max_evaluations=700)
    assert isinstance(result, RunResult) and result.folder is None
    recorded = json.loads((GOLDEN / "multiplication-scenario" / "best.json").read_text())
    assert result.to_dict() == recorded  # what `bt-search learn` wrote for these settings
    assert list(tmp_path.iterdir()) == []
    assert result.tree == parse(recorded["tree"])
    assert not result.validated and result.search_best_tree == result.tree


def test_learn_on_a_scenario_object_with_a_seed() -> None:
    sc = load_scenario(MULT)
    a = learn(sc, seed=2, method="random", max_evaluations=50)
    b = learn(MULT, seed=2, method="random", max_evaluations=50)
    assert a == b and a.seed == 2 and a.method == "random" and a.evaluations == 50
    assert a.stopped == "budget"


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"rounds": -3}, "learning.rounds: expected a positive integer, got -3"),
    ({"sampels_per_round": 5}, "did you mean 'samples_per_round'"),
    ({"method": "mcdag"}, "did you mean 'mcdags'"),
    ({"seed": -1}, "multiplication.yaml: seed: expected an integer in [0, 4294967295]"),
    ({"runtime": "fastest"}, "runtime: unknown value 'fastest'"),
    ({"executor": "threads"}, "unknown executor 'threads'"),
])
def test_bad_settings_are_refused_before_anything_is_written(
        tmp_path: pathlib.Path, kwargs: dict[str, Any], message: str) -> None:
    out = tmp_path / "run"
    with pytest.raises(UserInputError) as info:
        learn(MULT, out=out, max_evaluations=10, **kwargs)
    assert message in str(info.value) and "\n" not in str(info.value)
    assert not out.exists()


def test_a_stopped_run_resumes_to_the_uninterrupted_answer(tmp_path: pathlib.Path) -> None:
    full = learn(MULT, out=tmp_path / "full", max_evaluations=300)
    assert full.folder == str(tmp_path / "full")
    assert json.loads((tmp_path / "full" / "best.json").read_text()) == full.to_dict()
    stop = StopSwitch()
    seen: list[tuple[int, int]] = []

    def progress(record: Mapping[str, Any], total: int) -> None:
        seen.append((record["evaluation"], total))
        if record["evaluation"] == 120:
            stop.request()

    part = learn(MULT, out=tmp_path / "part", max_evaluations=300, progress=progress, stop=stop)
    assert part.stopped == "interrupted" and part.evaluations == 120
    assert seen == [(k, 300) for k in range(1, 121)]
    checkpoint = json.loads((tmp_path / "part" / "checkpoint.json").read_text())
    assert checkpoint["done"] is False and checkpoint["evaluations"] == 120
    again = resume(tmp_path / "part")
    assert again.to_dict() == full.to_dict()
    assert ((tmp_path / "part" / "progress.jsonl").read_bytes()
            == (tmp_path / "full" / "progress.jsonl").read_bytes())
    with pytest.raises(UserInputError, match="a run is already there"):
        learn(MULT, out=tmp_path / "full", max_evaluations=10)


def test_evaluate_a_tree_in_any_form(tmp_path: pathlib.Path) -> None:
    text = evaluate(MULT, GOOD_TREE)
    assert text.mean == 10 / 16 and text.sem == 0.0 and text.episodes == 1
    assert text.seed == 100000 and text.manual_mean is None and text.normalized is None
    assert evaluate(MULT, parse(GOOD_TREE)) == text
    best = tmp_path / "best.json"
    best.write_text(json.dumps({"tree": GOOD_TREE}))
    assert evaluate(MULT, str(best)).mean == text.mean
    assert "manual_mean" not in text.to_dict() and "rewards" not in text.to_dict()
    assert text.to_dict(rewards=True)["rewards"] == [10 / 16]


def test_evaluate_normalises_by_the_manual_design_on_the_same_worlds() -> None:
    res = evaluate("marine-fixed", MANUAL_TREE_TEXT, episodes=2,
                   seed=7, runtime="fast")
    assert res.episodes == 2 and res.seed == 7 and len(res.rewards) == 2
    assert res.manual_mean == res.mean and res.manual_sem == res.sem
    assert res.normalized == (1.0 if res.mean else None)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"episodes": 0}, "evaluation.episodes: expected a positive integer"),
    ({"seed": -2}, "evaluation.seed: expected an integer >= 0"),
    ({"runtime": "pytrees"}, "did you mean 'py_trees'"),
])
def test_evaluate_refuses_bad_arguments(kwargs: dict[str, Any], message: str) -> None:
    with pytest.raises(ScenarioError, match=message.replace("(", r"\(")):
        evaluate(MULT, GOOD_TREE, **kwargs)


def test_evaluate_checks_the_tree_against_the_scenario() -> None:
    with pytest.raises(UserInputError, match="unknown action '9'"):
        evaluate(MULT, "? ( [9] )")


class _Broken:
    groups = (Group("g", ("a",), ()),)
    default_action = None
    manual_tree = None

    def episode(self, tree: Tree, seed: int, runtime: str = "fast") -> EpisodeResult:
        raise ZeroDivisionError(f"world {seed} exploded")


def broken_task(params: Any) -> _Broken:
    return _Broken()


def test_a_failed_held_out_episode_raises_evaluation_error(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(registry._registered, "broken", "tests.bt_search.test_api:broken_task")
    with pytest.raises(EvaluationError, match=r"broken: tree '\? \( \[a\] \)': an episode of "
                       r"worlds 5-7 failed: .*world 5 exploded") as info:
        held_out("broken", {}, "? ( [a] )", 3, 5)
    assert isinstance(info.value, RuntimeError) and isinstance(info.value, BtSearchError)
