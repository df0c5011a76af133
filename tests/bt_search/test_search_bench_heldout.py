"""``bench --search``'s held-out column, equal-budget runs and the ``manual-heldout`` target
(issue 19's side-by-side table), on tiny budgets of the fast pick-and-place task."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
from typing import Any

import pytest

from bt_search.errors import UserInputError
from bt_search.evaluation.evaluator import held_out
from bt_search.experiments.search_bench import (
    MANUAL_HELDOUT,
    heldout_mean,
    parse_target,
    run_to_target,
    search_benchmark,
)
from bt_search.scenario.loader import load_scenario

ROOT = pathlib.Path(__file__).resolve().parents[2]
PICKPLACE = ROOT / "scenarios" / "pickplace-1.yaml"


def _bench(scenario: pathlib.Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bt_search", "bench", str(scenario),
                           "--search", "--workers", "1", *args],
                          capture_output=True, text=True, timeout=600, check=False,
                          env=dict(os.environ, PYTHONPATH=str(ROOT)))


def test_full_budget_trials_spend_the_budget_and_report_the_answer_held_out() -> None:
    res = _bench(PICKPLACE, "--methods", "gp,mcdags-sa", "--seeds", "2",
                 "--max-evaluations", "150", "--target", "-900", "--full-budget",
                 "--heldout-episodes", "3", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    sc = load_scenario(PICKPLACE)
    assert out["heldout_episodes"] == 3 and out["full_budget"] is True
    manual = held_out(sc.task_id, sc.task_params, str(sc.task.manual_tree), 3,
                      sc.evaluation.seed)["mean"]
    assert out["manual_heldout"] == pytest.approx(manual)
    for t in out["trials"]:
        assert t["evaluations"] == 150          # not stopped at the (easy) target
        assert t["reached"] and t["evaluations_to_target"] < 150
        expected = held_out(sc.task_id, sc.task_params, t["chosen_tree"], 3,
                            sc.evaluation.seed)["mean"]
        assert t["heldout_reward"] == pytest.approx(expected)
        # normalized from the do-nothing floor (a cost): the share of the way to the manual
        floor = held_out(sc.task_id, sc.task_params, "(task_done)", 3, sc.evaluation.seed)["mean"]
        assert t["heldout_normalized"] == pytest.approx((expected - floor) / (manual - floor))
    for row in out["rows"]:
        mine = sorted(t["heldout_reward"] for t in out["trials"] if t["method"] == row["method"])
        assert row["median_heldout_reward"] == pytest.approx(sum(mine) / 2)
    text = _bench(PICKPLACE, "--methods", "gp", "--seeds", "1", "--max-evaluations", "50",
                  "--heldout-episodes", "2")
    assert text.returncode == 0, text.stderr
    assert "median held-out reward" in text.stdout and "manual design" in text.stdout


def test_no_heldout_episodes_leave_the_column_empty() -> None:
    sc = load_scenario(PICKPLACE)
    rows = search_benchmark(sc, ["gp"], [0], 40, target=-900.0, heldout_episodes=0)
    assert rows[0]["median_heldout_reward"] is None


def _incumbents(sc_json: str, source: str, seed: int, budget: int) -> list[tuple[int, str]]:
    """(evaluation, incumbent) after every evaluation of a plain learner run, the trial's."""
    from bt_search.scenario.loader import scenario_from_mapping
    from bt_search.search.learner import Learner

    base = scenario_from_mapping(json.loads(sc_json), source).with_seed(seed)
    scenario = base.with_learning(base.learning.replace(
        method="mcdags-sa", max_evaluations=budget, rounds=100_000))
    seen: list[tuple[int, str]] = []
    learner: Learner | None = None

    def on_evaluation(rec: dict[str, Any]) -> None:
        assert learner is not None and learner.best_tree is not None
        seen.append((int(rec["evaluation"]), learner.best_tree))

    learner = Learner(scenario, on_evaluation=on_evaluation)
    learner.run()
    return seen


def test_manual_heldout_target_is_the_first_incumbent_at_least_the_manual_held_out() -> None:
    sc = load_scenario(PICKPLACE)
    budget, episodes, reference = 200, 2, -790.0
    # the reference stands in for the manual design's held-out reward: one a tiny run crosses
    trial = run_to_target(sc.to_json(), sc.source, "mcdags-sa", 0, budget, MANUAL_HELDOUT,
                          False, episodes, reference)
    plain = run_to_target(sc.to_json(), sc.source, "mcdags-sa", 0, budget, 1e9, False,
                          episodes, reference)
    # held-out episodes are not learning evaluations: the search is the same run
    assert (trial.evaluations, trial.final_reward, trial.best_tree) == (
        plain.evaluations, plain.final_reward, plain.best_tree)
    assert trial.heldout_reward == pytest.approx(plain.heldout_reward)
    # reached at the first evaluation whose incumbent is at least the reference held out
    expected = None
    checks = 0
    measured: dict[str, float] = {}
    for k, tree in _incumbents(sc.to_json(), sc.source, 0, budget):
        if tree not in measured:
            measured[tree] = heldout_mean(sc, tree, episodes)
            checks += 1
        if measured[tree] >= reference:
            expected = k
            break
    assert expected is not None, "the reference must be crossed for this test to mean much"
    assert trial.reached and trial.evaluations_to_target == expected
    assert trial.heldout_checks == checks >= 1
    # and it stops there unless told to spend the budget
    stopped = run_to_target(sc.to_json(), sc.source, "mcdags-sa", 0, budget, MANUAL_HELDOUT,
                            True, episodes, reference)
    assert stopped.evaluations_to_target == expected
    assert expected <= stopped.evaluations < budget


def test_target_text_is_a_number_or_manual_heldout() -> None:
    assert parse_target("-15.15") == -15.15
    assert parse_target("manual-heldout") == MANUAL_HELDOUT
    for bad in ("best", "nan", "inf"):
        with pytest.raises(UserInputError) as e:
            parse_target(bad)
        assert "\n" not in str(e.value) and "--target" in str(e.value)
    res = _bench(PICKPLACE, "--methods", "gp", "--seeds", "1", "--target", "optimum")
    assert res.returncode != 0 and "manual-heldout" in res.stderr
    res = _bench(ROOT / "scenarios" / "multiplication.yaml", "--methods", "gp",
                 "--seeds", "1", "--max-evaluations", "20", "--target", "manual-heldout")
    assert res.returncode != 0 and "manual design" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1   # before any trial runs


def test_manual_heldout_target_from_the_command_line() -> None:
    res = _bench(PICKPLACE, "--methods", "gp", "--seeds", "1", "--max-evaluations", "30",
                 "--target", "manual-heldout", "--heldout-episodes", "1", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert out["target"] == MANUAL_HELDOUT and out["manual_heldout"] < 0
    (trial,) = out["trials"]
    # 30 evaluations are far from the manual design (-15.5): not reached, but measured
    assert not trial["reached"] and trial["evaluations_to_target"] is None
    assert trial["heldout_checks"] >= 1 and trial["evaluations"] == 30


def test_a_trial_keeps_its_curve_and_other_targets_are_read_from_it() -> None:
    from bt_search.api import as_scenario
    from bt_search.experiments.search_bench import (
        Trial,
        evaluations_to,
        format_table,
        run_to_target,
        summarise,
    )

    sc = as_scenario("multiplication")  # by name: wherever the shipped files are
    trial = run_to_target(sc.to_json(), sc.source, "mcdags-sa", 0, 300, 1.0, False)
    curve = trial.improvements
    assert curve and [e for e, _ in curve] == sorted({e for e, _ in curve})
    assert [f for _, f in curve] == sorted(f for _, f in curve)  # only new bests
    assert curve[-1][1] == trial.final_reward
    halfway = curve[len(curve) // 2]
    assert evaluations_to(trial, halfway[1]) == halfway[0]
    assert evaluations_to(trial, 2.0) is None
    # by hand: two trials reach 0.5 at 10 and 30, one never does
    made = [Trial("m", s, False, None, f, 40, 1.0, None, None, None, improvements=c)
            for s, (f, c) in enumerate([(0.6, [[3, 0.1], [10, 0.6]]),
                                        (0.5, [[30, 0.5]]), (0.2, [[5, 0.2]])])]
    (row,) = summarise(made, ["m"], [0.5])
    assert row["also"] == [{"target": 0.5, "reached": 2, "median_evaluations": 20}]
    assert "| reached 0.5 | median evaluations to 0.5 |" in format_table([row])
    assert "| 2/3 | 20 |" in format_table([row])


def test_a_trial_records_its_answers_held_out_figures_and_the_table_counts_completion() -> None:
    from bt_search.api import as_scenario
    from bt_search.experiments.search_bench import format_table, run_to_target, summarise

    sc = as_scenario("pickplace-1")
    trial = run_to_target(sc.to_json(), sc.source, "random", 0, 40, -15.15, False, 1)
    assert trial.heldout_info["completed"] in (0.0, 1.0)
    assert trial.heldout_info["cost"] == pytest.approx(-trial.heldout_reward)  # type: ignore[operator]
    (row,) = summarise([trial], ["random"])
    assert row["completed"] == int(trial.heldout_info["completed"])
    assert "completed held out" in format_table([row])
