"""The comparison experiment: files, tables, plot, skipping, resuming, plot_only, determinism."""

from __future__ import annotations

import csv
import io
import json
import os
import pathlib
import shutil
import sys
from collections.abc import Mapping
from typing import Any

import numpy as np
import pytest
from matplotlib.image import imread

from bt_search import evaluate, learn
from bt_search.errors import UserInputError
from bt_search.experiments.experiment import TrialJob, run_experiment, run_experiment_trial
from bt_search.io.files import read_jsonl
from bt_search.io.plots import identical_curve, phase_spans, resample
from bt_search.tasks import registry
from bt_search.tasks.multiplication import MultiplicationTask
from bt_search.tree.model import Tree, parse

ROOT = pathlib.Path(__file__).resolve().parents[2]
MULT = str(ROOT / "bt_search" / "scenarios" / "multiplication.yaml")
METHODS = ["mcdags-sa", "random"]
BUDGET = 200


class ManualMultiplication(MultiplicationTask):
    """Multiplication with a (mediocre) manual design, to exercise normalisation."""

    @property
    def manual_tree(self) -> Tree | None:
        return parse("? ( -> ( (0) [0] ) -> ( [1] ) )")


def make_manual_task(params: Mapping[str, object]) -> ManualMultiplication:
    return ManualMultiplication()


registry.register("multiplication-manual", f"{__name__}:make_manual_task")
assert sys.modules[__name__].make_manual_task is make_manual_task


def files(out: pathlib.Path) -> dict[str, float]:
    """Every file under ``out`` with its modification time (ns)."""
    return {str(p.relative_to(out)): p.stat().st_mtime_ns for p in out.rglob("*") if p.is_file()}


@pytest.fixture(scope="module")
def experiment(tmp_path_factory: pytest.TempPathFactory) -> tuple[pathlib.Path, dict[str, Any]]:
    out = tmp_path_factory.mktemp("exp") / "out"
    summary = run_experiment(MULT, METHODS, 2, str(out), max_evaluations=BUDGET, workers=2)
    return out, summary


def read_csv(path: pathlib.Path) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(path.read_text(encoding="utf-8"))))


def best(out: pathlib.Path, method: str, k: int) -> dict[str, Any]:
    data: dict[str, Any] = json.loads((out / method / f"trial-{k}" / "best.json").read_text())
    return data


def test_files(experiment: tuple[pathlib.Path, dict[str, Any]]) -> None:
    out, summary = experiment
    assert summary["ran"] == 4 and summary["skipped"] == 0 and summary["missing"] == []
    for name in ("experiment.json", "results.csv", "results.md", "trials.csv",
                 "convergence.png"):
        assert (out / name).is_file(), name
    for m in METHODS:
        for k in range(2):
            folder = out / m / f"trial-{k}"
            records, _ = read_jsonl(str(folder / "progress.jsonl"))
            assert [r["evaluation"] for r in records] == list(range(1, BUDGET + 1))
            b = best(out, m, k)
            assert b["method"] == m and b["seed"] == k and b["trial"] == k
            assert b["evaluations"] == BUDGET
            assert b["reward"] == max(r["reward"] for r in records)
            assert b["reward"] == records[-1]["best_reward"]
            assert parse(b["tree"])
            assert b["heldout_mean"] == pytest.approx(b["reward"])  # deterministic task
            assert b["manual_reward"] is None and b["normalized"] is None  # no manual tree
            run = json.loads((folder / "run.json").read_text())
            assert run["scenario"]["seed"] == k and run["scenario"]["learning"]["method"] == m


def test_tables(experiment: tuple[pathlib.Path, dict[str, Any]]) -> None:
    out, summary = experiment
    rows = read_csv(out / "results.csv")
    assert [r["method"] for r in rows] == METHODS
    for r in rows:
        rewards = [best(out, r["method"], k)["reward"] for k in range(2)]
        assert int(r["trials"]) == 2
        assert float(r["reward_mean"]) == pytest.approx(np.mean(rewards))
        assert float(r["reward_sem"]) == pytest.approx(np.std(rewards, ddof=1) / np.sqrt(2))
        assert float(r["reward_best"]) == max(rewards)
        assert float(r["optimum"]) == 1.0
        assert int(r["reached_optimum"]) == sum(x >= 1.0 for x in rewards)
        assert r["normalized_mean"] == ""  # no manual design in this task
        assert summary["methods"][r["method"]]["reward_mean"] == pytest.approx(np.mean(rewards))
    trials = read_csv(out / "trials.csv")
    assert [(t["method"], t["trial"]) for t in trials] == [
        (m, str(k)) for m in METHODS for k in range(2)]
    md = (out / "results.md").read_text(encoding="utf-8")
    table = [line for line in md.splitlines() if line.startswith("|")]
    assert len(table) == 2 + len(METHODS)
    assert "Reached optimum" in table[0] and "Normalized" not in table[0]
    assert table[2].startswith("| MCDAGS+SA (`mcdags-sa`) | 2 | ")
    assert table[3].startswith("| Random search (`random`) | 2 | ")
    assert " / 2 |" in table[2]


def test_convergence_png(experiment: tuple[pathlib.Path, dict[str, Any]]) -> None:
    out, _ = experiment
    img = imread(str(out / "convergence.png"))
    assert img.shape[0] > 300 and img.shape[1] > 500
    rgb = img[..., :3]
    assert np.mean(rgb.min(axis=2) < 0.9) > 0.02  # not blank
    assert np.mean(rgb.max(axis=2) - rgb.min(axis=2) > 0.2) > 0.002  # coloured curves


def test_identical_curves_are_recognised() -> None:
    a = np.array([0.5, 0.75, np.nan])
    drawn = [("mcdags-sa", a), ("mcts-sa", np.array([0.5, 0.6, np.nan]))]
    assert identical_curve(drawn, a.copy()) == "mcdags-sa"
    assert identical_curve(drawn, np.array([0.5, 0.6, np.nan])) == "mcts-sa"
    assert identical_curve(drawn, np.array([0.5, 0.75, 0.8])) is None
    assert identical_curve([], a) is None


def test_rerun_skips_finished_trials(experiment: tuple[pathlib.Path, dict[str, Any]]) -> None:
    out, first = experiment
    before = files(out)
    again = run_experiment(MULT, METHODS, 2, str(out), max_evaluations=BUDGET, workers=2)
    assert again["ran"] == 0 and again["skipped"] == 4
    after = files(out)
    for name, mtime in before.items():
        if "trial-" in name:
            assert after[name] == mtime, f"{name} was rewritten"
    assert again["methods"] == first["methods"]


def test_more_trials_extend_the_experiment(tmp_path: pathlib.Path,
                                           experiment: tuple[pathlib.Path, dict[str, Any]]
                                           ) -> None:
    src, _ = experiment
    out = tmp_path / "out"
    shutil.copytree(src, out)
    summary = run_experiment(MULT, ["random"], 3, str(out), max_evaluations=BUDGET, workers=1)
    assert summary["ran"] == 1 and summary["skipped"] == 2
    assert best(out, "random", 2)["seed"] == 2
    # mcdags-sa has trials 0 and 1 only: not listed in this call, so not tabulated
    assert [r["method"] for r in read_csv(out / "results.csv")] == ["random"]
    spec = json.loads((out / "experiment.json").read_text())
    assert spec["methods"] == METHODS and spec["trials"] == 3


def test_plot_only_runs_nothing(tmp_path: pathlib.Path,
                                experiment: tuple[pathlib.Path, dict[str, Any]]) -> None:
    src, first = experiment
    out = tmp_path / "out"
    shutil.copytree(src, out)
    for name in ("results.csv", "results.md", "trials.csv", "convergence.png"):
        (out / name).unlink()
    shutil.rmtree(out / "random" / "trial-1")  # an unfinished trial is reported, not run
    before = files(out)
    summary = run_experiment("no/such/scenario.yaml", METHODS, 2, str(out), plot_only=True)
    assert summary["ran"] == 0 and summary["missing"] == ["random/trial-1"]
    after = files(out)
    assert {k: v for k, v in after.items() if k in before} == before
    for name in ("results.csv", "results.md", "trials.csv", "convergence.png"):
        assert (out / name).is_file()
    assert summary["methods"]["mcdags-sa"] == first["methods"]["mcdags-sa"]
    assert summary["methods"]["random"]["trials"] == 1
    assert "Not finished (1): random/trial-1." in (out / "results.md").read_text()


def test_plot_only_needs_an_experiment(tmp_path: pathlib.Path) -> None:
    with pytest.raises(UserInputError, match="no experiment here"):
        run_experiment(MULT, METHODS, 2, str(tmp_path / "none"), plot_only=True)


def test_partial_trial_is_resumed_identically(
        tmp_path: pathlib.Path, experiment: tuple[pathlib.Path, dict[str, Any]]) -> None:
    src, _ = experiment
    out = tmp_path / "out"
    shutil.copytree(src, out)
    folder = out / "mcdags-sa" / "trial-1"
    log = folder / "progress.jsonl"
    full = log.read_bytes()
    lines = full.splitlines(keepends=True)
    log.write_bytes(b"".join(lines[:120]) + lines[120][:25])  # killed mid-line
    (folder / "best.json").unlink()
    summary = run_experiment(MULT, METHODS, 2, str(out), max_evaluations=BUDGET, workers=1)
    assert summary["ran"] == 1 and summary["skipped"] == 3
    assert log.read_bytes() == full
    resumed = best(out, "mcdags-sa", 1)
    original = best(src, "mcdags-sa", 1)
    assert resumed["resumed"] is True
    for key in ("tree", "reward", "evaluations", "heldout_mean"):
        assert resumed[key] == original[key], key


def job(folder: pathlib.Path, method: str = "mcdags-sa", trial: int = 1) -> TrialJob:
    from bt_search.scenario.loader import load_scenario

    sc = load_scenario(MULT)
    return TrialJob(json.dumps(dict(sc.raw)), MULT, method, trial, str(folder), BUDGET, 1,
                    100000, None)


def test_same_trial_twice_gives_the_same_tree(
        tmp_path: pathlib.Path, experiment: tuple[pathlib.Path, dict[str, Any]]) -> None:
    src, _ = experiment
    a = run_experiment_trial(job(tmp_path / "a"))
    b = run_experiment_trial(job(tmp_path / "b"))
    assert a["tree"] == b["tree"] and a["reward"] == b["reward"]
    assert a["tree"] == best(src, "mcdags-sa", 1)["tree"]  # serial here, a worker process there
    ra, _ = read_jsonl(str(tmp_path / "a" / "progress.jsonl"))
    rb, _ = read_jsonl(str(tmp_path / "b" / "progress.jsonl"))
    for k, (x, y) in enumerate(zip(ra, rb, strict=True)):
        assert (x["tree"], x["reward"]) == (y["tree"], y["reward"]), f"evaluation {k + 1}"
    other = run_experiment_trial(job(tmp_path / "c", trial=0))
    assert other["seed"] == 0 and a["seed"] == 1


def test_manual_design_normalisation(tmp_path: pathlib.Path) -> None:
    scenario = tmp_path / "manual.yaml"
    scenario.write_text("name: mult-manual\ntask: multiplication-manual\n"
                        "learning: {episodes_per_evaluation: 1}\n"
                        "evaluation: {episodes: 2, seed: 5}\n", encoding="utf-8")
    out = tmp_path / "out"
    summary = run_experiment(str(scenario), ["mcdags"], 2, str(out), max_evaluations=60,
                             workers=1)
    manual = ManualMultiplication().episode(parse("? ( -> ( (0) [0] ) -> ( [1] ) )")).reward
    for k in range(2):
        b = best(out, "mcdags", k)
        assert b["manual_reward"] == pytest.approx(manual)
        assert b["manual_heldout_mean"] == pytest.approx(manual)
        assert b["normalized"] == pytest.approx(b["heldout_mean"] / manual)
        assert b["normalized_reward"] == pytest.approx(b["reward"] / manual)
    row = read_csv(out / "results.csv")[0]
    assert float(row["normalized_mean"]) == pytest.approx(
        np.mean([best(out, "mcdags", k)["normalized"] for k in range(2)]))
    md = (out / "results.md").read_text()
    assert "Normalized (mean ± s.e.)" in md and "manual design:" in md
    assert summary["methods"]["mcdags"]["normalized_mean"] == pytest.approx(
        float(row["normalized_mean"]))
    spec = json.loads((out / "experiment.json").read_text())
    assert spec["manual_heldout"]["mean"] == pytest.approx(manual)
    assert imread(str(out / "convergence.png")).shape[0] > 300


def test_a_trial_answers_what_learn_answers(tmp_path: pathlib.Path) -> None:
    """With validation, a trial's tree is the one ``learn`` chooses for the same seed, and
    its held-out figures are that tree's (not the search's raw best's)."""
    scenario = tmp_path / "validated.yaml"
    scenario.write_text("name: mult-validated\ntask: multiplication-manual\n"
                        "learning: {episodes_per_evaluation: 1, validation_episodes: 2,\n"
                        "           validation_candidates: 4}\n"
                        "evaluation: {episodes: 2, seed: 5}\n", encoding="utf-8")
    out = tmp_path / "out"
    run_experiment(str(scenario), ["mcdags"], 2, str(out), max_evaluations=80, workers=1)
    manual = ManualMultiplication().episode(parse("? ( -> ( (0) [0] ) -> ( [1] ) )")).reward
    for k in range(2):
        b = best(out, "mcdags", k)
        answer = learn(str(scenario), seed=k, method="mcdags", max_evaluations=80).to_dict()
        for key in ("tree", "reward", "search_best_tree", "search_best_reward",
                    "validation_reward", "validation_candidates", "manual_validation_reward",
                    "normalized_reward", "manual_reward", "reconstructed", "training_seeds"):
            assert b[key] == answer[key], (k, key)
        assert len(b["validation_candidates"]) == 4
        assert b["tree"] == max(b["validation_candidates"], key=lambda c: (c[2], c[1]))[0]
        assert b["manual_validation_reward"] == pytest.approx(manual)
        assert b["normalized_reward"] == pytest.approx(b["validation_reward"] / manual)
        held = evaluate(str(scenario), b["tree"], runtime="fast")
        assert b["heldout_mean"] == held.mean and b["normalized"] == held.normalized
    trials = read_csv(out / "trials.csv")
    assert [float(t["validation_reward"]) for t in trials] == [
        best(out, "mcdags", k)["validation_reward"] for k in range(2)]
    assert "validation worlds" in (out / "results.md").read_text()


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"methods": ["mcdags-sa", "mcdag"]}, r"unknown method 'mcdag' \(did you mean 'mcdags'\?\)"
                                          r".*mcdags-sa, mcdags, mcts-sa"),
    ({"methods": []}, "methods: expected one or more of mcdags-sa"),
    ({"methods": ["random", "random"]}, "'random' is given twice"),
    ({"trials": 0}, "trials: expected a positive integer, got 0"),
    ({"trials": "2"}, "trials: expected a positive integer, got '2'"),
    ({"max_evaluations": -5}, "max_evaluations: expected a positive integer"),
    ({"workers": 0}, "workers: expected a positive integer"),
    ({"heldout_episodes": 0}, "heldout_episodes: expected a positive integer"),
])
def test_bad_inputs(tmp_path: pathlib.Path, kwargs: dict[str, Any], message: str) -> None:
    args: dict[str, Any] = {"methods": METHODS, "trials": 1, "max_evaluations": 10}
    args.update(kwargs)
    out = tmp_path / "out"
    with pytest.raises(UserInputError, match=message):
        run_experiment(MULT, args.pop("methods"), args.pop("trials"), str(out), **args)
    assert not out.exists()


def test_comma_separated_methods(tmp_path: pathlib.Path) -> None:
    summary = run_experiment(MULT, "random, mcts-sa", 1, str(tmp_path / "o"), max_evaluations=20,
                             workers=1)
    assert list(summary["methods"]) == ["random", "mcts-sa"]


def test_refuses_a_different_experiment_in_the_same_folder(
        tmp_path: pathlib.Path, experiment: tuple[pathlib.Path, dict[str, Any]]) -> None:
    src, _ = experiment
    out = tmp_path / "out"
    shutil.copytree(src, out)
    with pytest.raises(UserInputError, match="different max evaluations"):
        run_experiment(MULT, METHODS, 2, str(out), max_evaluations=BUDGET + 1)
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    with pytest.raises(UserInputError, match="not empty and is not an experiment"):
        run_experiment(MULT, METHODS, 1, str(other), max_evaluations=10)
    with pytest.raises(UserInputError, match="no such file"):
        run_experiment(str(tmp_path / "missing.yaml"), METHODS, 1, str(tmp_path / "x"))


def test_resample_step_curves() -> None:
    xs = np.array([1.0, 2.0, 5.0])
    ys = np.array([0.1, 0.3, 0.7])
    grid = np.array([0.0, 1.0, 1.5, 2.0, 4.9, 5.0, 9.0])
    got = resample(xs, ys, grid)
    assert np.isnan(got[0])
    assert got[1:].tolist() == [0.1, 0.1, 0.3, 0.3, 0.7, 0.7]


def test_trial_folder_is_a_learn_run(experiment: tuple[pathlib.Path, dict[str, Any]]) -> None:
    out, _ = experiment
    from bt_search.io.run_folder import read_run

    run = read_run(str(out / "random" / "trial-0"))
    assert run["scenario"]["learning"]["max_evaluations"] == BUDGET
    checkpoint = json.loads((out / "random" / "trial-0" / "checkpoint.json").read_text())
    assert checkpoint["done"] is True and checkpoint["evaluations"] == BUDGET
    assert os.path.getsize(out / "random" / "trial-0" / "progress.jsonl") > 0


def test_phase_spans_cover_each_run_of_a_phase() -> None:
    phases = ["mcdags"] * 3 + ["climb"] * 2 + ["mcdags"] + ["sa"] * 2 + ["climb"]
    records = [{"evaluation": k + 1, "phase": p} for k, p in enumerate(phases)]
    assert phase_spans(records, ("sa", "climb")) == [
        ("climb", (4, 6)), ("sa", (7, 9)), ("climb", (9, 9))]
    assert phase_spans(records, ("random",)) == []
    assert phase_spans([], ("sa",)) == []
