"""The comparison experiment: files, tables, plot, skipping, resuming, plot_only, determinism."""

from __future__ import annotations

import csv
import io
import json
import os
import pathlib
import shutil
import sys
from collections import Counter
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
MULT = str(ROOT / "scenarios" / "multiplication.yaml")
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
    # the tables are the folder's: mcdags-sa, not run by this call, has trials 0 and 1 of 3
    rows = {r["method"]: r for r in read_csv(out / "results.csv")}
    assert list(rows) == ["mcdags-sa", "random"]
    assert (rows["mcdags-sa"]["trials"], rows["random"]["trials"]) == ("2", "3")
    assert summary["missing"] == ["mcdags-sa/trial-2"]
    assert "Not finished (1): mcdags-sa/trial-2." in (out / "results.md").read_text()
    spec = json.loads((out / "experiment.json").read_text())
    assert spec["methods"] == METHODS and spec["trials"] == 3


def test_plot_only_runs_nothing(tmp_path: pathlib.Path,
                                experiment: tuple[pathlib.Path, dict[str, Any]]) -> None:
    src, first = experiment
    out = tmp_path / "out"
    shutil.copytree(src, out)
    for name in ("results.csv", "results.md", "trials.csv", "convergence.png", "trials.png"):
        (out / name).unlink()
    shutil.rmtree(out / "random" / "trial-1")  # an unfinished trial is reported, not run
    spec_before = json.loads((out / "experiment.json").read_text())
    before = files(out)
    summary = run_experiment("no/such/scenario.yaml", METHODS, 2, str(out), plot_only=True)
    assert summary["ran"] == 0 and summary["missing"] == ["random/trial-1"]
    after = files(out)
    # experiment.json's report keys follow the trials (one fewer now); the rest is unchanged
    spec_after = json.loads((out / "experiment.json").read_text())
    report_keys = ("statistics", "trial_rounds", "sa_warnings")
    assert ({k: v for k, v in spec_after.items() if k not in report_keys}
            == {k: v for k, v in spec_before.items() if k not in report_keys})
    assert spec_after["statistics"]["methods"]["random"]["n"] == 1
    before.pop("experiment.json")
    assert {k: v for k, v in after.items() if k in before} == before
    for name in ("results.csv", "results.md", "trials.csv", "convergence.png", "trials.png"):
        assert (out / name).is_file()
    assert summary["methods"]["mcdags-sa"] == first["methods"]["mcdags-sa"]
    assert summary["methods"]["random"]["trials"] == 1
    assert "Not finished (1): random/trial-1." in (out / "results.md").read_text()


def test_a_results_folder_without_the_logs_replots_and_resumes(
        tmp_path: pathlib.Path, experiment: tuple[pathlib.Path, dict[str, Any]]) -> None:
    """Each finished trial's curve.csv holds its whole best-so-far curve, so a folder kept
    small (the logs dropped, as the result folders under docs/results/ are) draws the same
    plot and counts its trials finished."""
    src, first = experiment
    out = tmp_path / "small"
    shutil.copytree(src, out)
    logs = sorted(out.rglob("progress.jsonl"))
    assert len(logs) == 2 * len(METHODS)
    for log in logs:
        rows = read_csv(log.parent / "curve.csv")
        records = [json.loads(line) for line in log.read_text().splitlines()]
        assert int(rows[0]["evaluation"]) == 1
        assert int(rows[-1]["evaluation"]) == len(records)
        xs = np.asarray([float(r["evaluation"]) for r in rows])
        ys = np.asarray([float(r["best_reward"]) for r in rows])
        grid = np.arange(1.0, len(records) + 1.0)
        assert list(resample(xs, ys, grid)) == [r["best_reward"] for r in records]
        log.unlink()
    (out / "convergence.png").unlink()
    summary = run_experiment("no/such/scenario.yaml", METHODS, 2, str(out), plot_only=True)
    assert summary["methods"] == first["methods"]
    assert (out / "convergence.png").read_bytes() == (src / "convergence.png").read_bytes()
    again = run_experiment(MULT, METHODS, 2, str(out), max_evaluations=BUDGET, workers=1)
    assert again["ran"] == 0 and again["skipped"] == 2 * len(METHODS)
    (out / "random" / "trial-0" / "curve.csv").unlink()
    with pytest.raises(UserInputError, match=r"without progress\.jsonl or curve\.csv"):
        run_experiment(MULT, METHODS, 2, str(out), plot_only=True)


def test_plot_only_tabulates_the_folders_methods_and_trials_unless_told(
        tmp_path: pathlib.Path, experiment: tuple[pathlib.Path, dict[str, Any]]) -> None:
    src, first = experiment
    out = tmp_path / "out"
    shutil.copytree(src, out)
    summary = run_experiment("no/such/scenario.yaml", None, None, str(out), plot_only=True)
    assert summary["methods"] == first["methods"]
    assert {m: r["trials"] for m, r in summary["methods"].items()} == dict.fromkeys(METHODS, 2)
    one = run_experiment("no/such/scenario.yaml", METHODS[:1], 1, str(out), plot_only=True)
    assert list(one["methods"]) == METHODS[:1] and one["methods"][METHODS[0]]["trials"] == 1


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
    # with a manual design, the statistics are on the held-out normalized reward
    stats = spec["statistics"]
    assert stats["measure"] == "normalized" and stats["label"] == "held-out normalized reward"
    assert stats["methods"]["mcdags"]["values"] == [best(out, "mcdags", k)["normalized"]
                                                    for k in range(2)]
    assert stats["reference"] == "mcdags" and stats["reference_is_default"] is False
    assert stats["comparisons"] == []
    assert "95% CI (normalized)" in md and "`mcdags-sa` is not in this experiment" in md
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
    with pytest.raises(UserInputError, match=r"different max_evaluations \(200 there, 201 now\)"):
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


def test_statistics_in_the_tables_and_experiment_json(
        experiment: tuple[pathlib.Path, dict[str, Any]]) -> None:
    from bt_search.experiments.significance import describe, holm, mann_whitney

    out, summary = experiment
    spec = json.loads((out / "experiment.json").read_text())
    stats = spec["statistics"]
    assert stats == json.loads(json.dumps(summary["statistics"]))
    # multiplication has no manual design: the statistics are on the held-out reward
    assert stats["measure"] == "heldout_mean" and stats["label"] == "held-out reward"
    assert stats["reference"] == "mcdags-sa" and stats["reference_is_default"] is True
    assert stats["bootstrap"]["method"] == "percentile"
    values = {m: [best(out, m, k)["heldout_mean"] for k in range(2)] for m in METHODS}
    for m in METHODS:
        d = stats["methods"][m]
        assert d["values"] == values[m]
        assert {k: d[k] for k in ("n", "mean", "sem", "ci_low", "ci_high")} == describe(values[m])
    (comparison,) = stats["comparisons"]
    assert comparison["method"] == "random"
    u, p = mann_whitney(values["mcdags-sa"], values["random"])  # type: ignore[misc]
    assert comparison["u"] == u and comparison["p"] == p
    assert comparison["p_holm"] == holm([p])[0] and comparison["significant"] == (p <= 0.05)
    from bt_search.experiments.significance import wilcoxon_paired

    (paired,) = stats["paired_comparisons"]  # trial k of each method: seed k, a pair
    test = wilcoxon_paired(values["mcdags-sa"], values["random"])
    assert paired["pairs"] == 2 and paired["p"] == (None if test is None else test[1])
    rows = {r["method"]: r for r in read_csv(out / "results.csv")}
    assert rows["random"]["p_holm"] == str(comparison["p_holm"])
    assert rows["mcdags-sa"]["p_holm"] == "" and rows["random"]["reference"] == "mcdags-sa"
    md = (out / "results.md").read_text(encoding="utf-8")
    head = next(line for line in md.splitlines() if line.startswith("| Method"))
    assert "p vs MCDAGS+SA (Holm)" in head and "Significant at 0.05" in head
    assert "95% CI (held-out reward)" in head
    ref_row = next(line for line in md.splitlines() if line.startswith("| MCDAGS+SA"))
    assert "(reference)" in ref_row
    other = next(line for line in md.splitlines() if line.startswith("| Random search"))
    assert ("| yes |" if comparison["significant"] else "| no |") in other
    assert "![Per-trial results](trials.png)" in md
    img = imread(str(out / "trials.png"))
    assert img.shape[0] > 300 and np.mean(img[..., :3].min(axis=2) < 0.9) > 0.01


def sa_scenario(tmp_path: pathlib.Path) -> str:
    """Multiplication with rounds so short that SA rounds fall inside a tiny budget."""
    import yaml

    data = yaml.safe_load(pathlib.Path(MULT).read_text())
    data["learning"].update(samples_per_round=40, initial_mcdags_rounds=1, sa_iterations=40,
                            sa_patience=20, climb_literals=0)
    path = tmp_path / "mult-sa.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return str(path)


def test_sa_rounds_are_counted_and_a_budget_without_sa_is_flagged(
        tmp_path: pathlib.Path, caplog: pytest.LogCaptureFixture,
        experiment: tuple[pathlib.Path, dict[str, Any]]) -> None:
    # a budget inside the first 10 rounds of 1000 samples: no SA round, and it says so
    src, summary = experiment
    assert summary["sa_warnings"] and "MCDAGS+SA (`mcdags-sa`): 2 of 2 trials ran no SA round" \
        in summary["sa_warnings"][0]
    assert "first SA round is round 11" in summary["sa_warnings"][0]
    assert "**Warning: no SA round ran.**" in (src / "results.md").read_text()
    assert best(src, "mcdags-sa", 0)["sa_rounds"] == 0
    assert best(src, "mcdags-sa", 0)["mcdags_rounds"] == 1
    # short rounds: SA runs in rounds 3, 5, ... and mcdags-sa differs from mcdags
    out = tmp_path / "out"
    with caplog.at_level("WARNING"):
        s = run_experiment(sa_scenario(tmp_path), ["mcdags-sa", "mcdags"], 2, str(out),
                           max_evaluations=240, workers=1)
    assert s["sa_warnings"] == [] and "no SA round" not in caplog.text
    for k in range(2):
        b = best(out, "mcdags-sa", k)
        records, _ = read_jsonl(str(out / "mcdags-sa" / f"trial-{k}" / "progress.jsonl"))
        assert b["sa_rounds"] >= 1 and b["sa_rounds"] == b["round_phases"]["sa"]
        assert b["mcdags_rounds"] >= 2
        assert b["mcdags_rounds"] + b["sa_rounds"] == b["rounds"]
        assert b["phase_evaluations"] == dict(Counter(r["phase"] for r in records))
        plain = best(out, "mcdags", k)
        assert plain["sa_rounds"] == 0 and plain["mcdags_rounds"] == plain["rounds"]
    logs = [(out / m / "trial-0" / "progress.jsonl").read_bytes() for m in ("mcdags-sa", "mcdags")]
    assert logs[0] != logs[1]  # with SA inside the budget, the two are different runs
    rounds = json.loads((out / "experiment.json").read_text())["trial_rounds"]
    assert [t["sa_rounds"] for t in rounds["mcdags-sa"]] == [
        best(out, "mcdags-sa", k)["sa_rounds"] for k in range(2)]
    md = (out / "results.md").read_text()
    assert "Warning" not in md and " sa" in md.split("Rounds per trial")[1]
    assert float(read_csv(out / "results.csv")[0]["sa_rounds_min"]) >= 1


def deterministic(out: pathlib.Path) -> dict[str, Any]:
    """Every file of an experiment folder but the lock files, with the run-time figures
    (seconds, whether a trial was resumed) left out."""
    timing = ("seconds", "resumed")
    got: dict[str, Any] = {}
    for p in sorted(out.rglob("*")):
        name = str(p.relative_to(out))
        if not p.is_file() or p.name == ".lock":
            continue
        if p.name == "best.json":
            got[name] = {k: v for k, v in json.loads(p.read_text()).items() if k not in timing}
        elif p.name == "trials.csv":
            got[name] = [{k: v for k, v in r.items() if k not in timing} for r in read_csv(p)]
        elif p.name == "checkpoint.json":
            got[name] = {k: v for k, v in json.loads(p.read_text()).items() if k != "seconds"}
        else:
            got[name] = p.read_bytes()
    return got


def test_a_partial_experiment_moved_to_another_path_resumes_to_the_same_result(
        tmp_path: pathlib.Path, experiment: tuple[pathlib.Path, dict[str, Any]]) -> None:
    """The state lives in the folder, with no absolute path: a partial experiment (trial 0
    of each method finished, one trial killed mid-way) copied elsewhere, as a clone of a
    repository holding it would be, resumes there to the uninterrupted run's files."""
    uninterrupted, _ = experiment
    first = tmp_path / "machine-a" / "runs" / "exp"
    run_experiment("multiplication", METHODS, 1, str(first), max_evaluations=BUDGET, workers=1)
    killed = first / "mcdags-sa" / "trial-1"
    spec = json.loads((first / "experiment.json").read_text())
    assert spec["source"] == "multiplication"  # the shipped name, not its installed path
    run_experiment_trial(TrialJob(json.dumps(spec["scenario"]), spec["source"], "mcdags-sa", 1,
                                  str(killed), BUDGET, 1, 100000, None))
    log = killed / "progress.jsonl"
    lines = log.read_bytes().splitlines(keepends=True)
    log.write_bytes(b"".join(lines[:90]) + lines[90][:30])  # killed mid-line
    (killed / "best.json").unlink()
    for name in ("best.xml", "best-tree.png", "convergence.png"):
        (killed / name).unlink(missing_ok=True)
    for p in first.rglob("*"):
        if p.is_file() and p.name != ".lock":
            assert str(first) not in p.read_text(errors="replace"), f"{p}: an absolute path"
    moved = tmp_path / "machine-b" / "clone" / "exp"
    shutil.copytree(first, moved)
    shutil.rmtree(tmp_path / "machine-a")
    summary = run_experiment("multiplication", METHODS, 2, str(moved),
                             max_evaluations=BUDGET, workers=1)
    assert summary["ran"] == 2 and summary["skipped"] == 2  # trial 0 of each method kept
    assert best(moved, "mcdags-sa", 1)["resumed"] is True
    got, want = deterministic(moved), deterministic(uninterrupted)
    assert sorted(got) == sorted(want)
    for name in want:
        assert got[name] == want[name], name


def test_variants_run_every_method_with_and_without_the_non_paper_settings(
        tmp_path: pathlib.Path) -> None:
    from bt_search.search.settings import NON_PAPER_SETTINGS, VARIANTS, LearningConfig

    out = tmp_path / "out"
    summary = run_experiment("multiplication", ["mcdags", "random-climb"], 1, str(out),
                             max_evaluations=150, workers=1, variants="paper,ours")
    keys = ["mcdags", "mcdags@paper", "random-climb", "random-climb@paper"]
    assert list(summary["methods"]) == keys
    paper = VARIANTS["paper"][1]
    assert set(paper) == set(NON_PAPER_SETTINGS)
    assert paper == {k: getattr(LearningConfig(), k) for k in NON_PAPER_SETTINGS}
    for method in ("mcdags", "random-climb"):
        ours = json.loads((out / method / "trial-0" / "run.json").read_text())
        theirs = json.loads((out / f"{method}@paper" / "trial-0" / "run.json").read_text())
        assert ours["scenario"]["learning"]["climb_literals"] == 2  # the scenario's own
        assert {k: theirs["scenario"]["learning"][k] for k in paper} == paper
        assert theirs["experiment"] == {"method": method, "trial": 0, "variant": "paper"}
        # a paper-settings trial is what learn gives with those settings on the same seed
        b = best(out, f"{method}@paper", 0)
        answer = learn("multiplication", seed=0, method=method, max_evaluations=150, **paper)
        assert (b["tree"], b["reward"], b["variant"]) == (str(answer.tree), answer.reward, "paper")
        assert best(out, method, 0)["variant"] == "ours"
    md = (out / "results.md").read_text()
    assert "| MCDAGS (paper settings) (`mcdags@paper`) | 1 |" in md
    assert "`climb_literals: 0`" in md
    assert [t["variant"] for t in read_csv(out / "trials.csv")] == [
        "ours", "paper", "ours", "paper"]
    spec = json.loads((out / "experiment.json").read_text())
    assert spec["variants"] == ["ours", "paper"]
    assert list(spec["statistics"]["methods"]) == keys
    # re-running with the default variant keeps the folder's paper rows and runs nothing;
    # the tables are still the whole folder's (a run of some rows does not drop the others)
    again = run_experiment("multiplication", ["mcdags"], 1, str(out), max_evaluations=150,
                           workers=1)
    assert again["ran"] == 0 and list(again["methods"]) == keys
    assert (out / "results.md").read_text() == md
    assert json.loads((out / "experiment.json").read_text())["variants"] == ["ours", "paper"]
    with pytest.raises(UserInputError, match=r"unknown variant 'papr' \(did you mean 'paper'"):
        run_experiment("multiplication", ["mcdags"], 1, str(tmp_path / "x"), variants="papr")


SA_SETTINGS = ["samples_per_round=40", "initial_mcdags_rounds=1", "sa_iterations=40",
               "sa_patience=20", "climb_literals=0"]
"""``--set`` assignments giving the scenario of :func:`sa_scenario`."""


def test_settings_change_every_trial_as_the_scenario_file_would(tmp_path: pathlib.Path) -> None:
    # --set on the shipped file runs the trials a copy of the file with those settings runs
    by_file, by_set = tmp_path / "file", tmp_path / "set"
    run_experiment(sa_scenario(tmp_path), ["mcdags-sa"], 1, str(by_file), max_evaluations=120,
                   workers=1)
    run_experiment(MULT, ["mcdags-sa"], 1, str(by_set), max_evaluations=120, workers=1,
                   settings=SA_SETTINGS)
    log = "mcdags-sa/trial-0/progress.jsonl"
    assert (by_set / log).read_bytes() == (by_file / log).read_bytes()
    assert best(by_set, "mcdags-sa", 0)["sa_rounds"] >= 1
    recorded = json.loads((by_set / "experiment.json").read_text())["scenario"]["learning"]
    assert recorded["initial_mcdags_rounds"] == 1 and recorded["samples_per_round"] == 40
    # the settings are part of the folder's scenario: resuming needs the same ones
    with pytest.raises(UserInputError, match="holds an experiment with a different scenario"):
        run_experiment(MULT, ["mcdags-sa"], 1, str(by_set), max_evaluations=120, workers=1,
                       settings=SA_SETTINGS[:-1])
    with pytest.raises(UserInputError, match=r"^--set: not with --plot-only"):
        run_experiment(MULT, ["mcdags-sa"], 1, str(by_set), plot_only=True,
                       settings=SA_SETTINGS)


def test_a_folder_from_before_a_learning_key_existed_resumes_and_a_change_is_named(
        tmp_path: pathlib.Path) -> None:
    out = tmp_path / "out"
    run_experiment(MULT, ["random"], 1, str(out), max_evaluations=60, workers=1,
                   settings=["climb_literals=0"])
    spec_path = out / "experiment.json"
    spec = json.loads(spec_path.read_text())
    del spec["scenario"]["learning"]["stop_reward"]  # as written before the key existed
    spec_path.write_text(json.dumps(spec), encoding="utf-8")
    summary = run_experiment(MULT, ["random"], 2, str(out), max_evaluations=60, workers=1,
                             settings=["climb_literals=0"])
    assert summary["ran"] == 1 and summary["skipped"] == 1  # the new key's default: the same
    with pytest.raises(UserInputError) as e:
        run_experiment(MULT, ["random"], 2, str(out), max_evaluations=60, workers=1,
                       settings=["climb_literals=1"])
    assert "a different scenario.learning.climb_literals (0 there, 1 now)" in str(e.value)


def test_the_budget_is_the_experiments_or_else_the_files_and_only_it_must_match(
        tmp_path: pathlib.Path) -> None:
    import yaml

    data = yaml.safe_load(pathlib.Path(MULT).read_text())
    data["learning"]["max_evaluations"] = 40
    path = tmp_path / "mult-40.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    out = tmp_path / "out"
    run_experiment(str(path), ["random"], 1, str(out), workers=1)
    assert json.loads((out / "experiment.json").read_text())["max_evaluations"] == 40
    assert best(out, "random", 0)["evaluations"] == 40
    # the file's own budget changes; the trials' budget is the experiment's, so it resumes
    data["learning"]["max_evaluations"] = 70
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    summary = run_experiment(str(path), ["random"], 2, str(out), max_evaluations=40, workers=1)
    assert summary["ran"] == 1 and summary["skipped"] == 1
    with pytest.raises(UserInputError, match=r"a different max_evaluations \(40 there, 70 now"):
        run_experiment(str(path), ["random"], 2, str(out), workers=1)


@pytest.mark.parametrize(("assignment", "message"), [
    ("method=gp", "--set method: set by the experiment itself (--methods, --max-evaluations); "
                  "not a setting to change"),
    ("rounds", "--set rounds: expected KEY=VALUE, a learning setting"),
    ("initial_mcdags_rounds=-1", "--set initial_mcdags_rounds=-1: "),
])
def test_a_bad_setting_is_refused_before_anything_is_written(
        tmp_path: pathlib.Path, assignment: str, message: str) -> None:
    out = tmp_path / "out"
    with pytest.raises(UserInputError) as e:
        run_experiment(MULT, ["mcdags-sa"], 1, str(out), max_evaluations=50, workers=1,
                       settings=[assignment])
    assert str(e.value).startswith(message) and "\n" not in str(e.value)
    assert not out.exists()


def test_evaluations_to_the_optimum_are_read_off_the_curves_and_tested(
        experiment: tuple[pathlib.Path, dict[str, Any]], tmp_path: pathlib.Path) -> None:
    from bt_search.experiments.significance import holm, mann_whitney

    src, _ = experiment
    out = tmp_path / "out"
    shutil.copytree(src, out)
    for m in METHODS:  # the fixture's trials never reach 1.0 in 200 evaluations
        for k in range(2):
            records, _ = read_jsonl(str(out / m / f"trial-{k}" / "progress.jsonl"))
            assert max(r["best_reward"] for r in records) < 1.0
    # one MCDAGS+SA trial's curve reaches the optimum at evaluation 150 (the report reads
    # the curve, so a folder without logs is enough to exercise it)
    folder = out / "mcdags-sa" / "trial-1"
    (folder / "progress.jsonl").unlink()
    (folder / "curve.csv").write_text("evaluation,best_reward\n1,0.25\n150,1.0\n200,1.0\n",
                                      encoding="utf-8")
    summary = run_experiment(MULT, None, None, str(out), max_evaluations=BUDGET,
                             plot_only=True)
    trials = {(t["method"], t["trial"]): t for t in read_csv(out / "trials.csv")}
    assert trials[("mcdags-sa", "1")]["evaluations_to_optimum"] == "150.0"
    assert [trials[k]["evaluations_to_optimum"] for k in
            [("mcdags-sa", "0"), ("random", "0"), ("random", "1")]] == ["", "", ""]
    rows = {r["method"]: r for r in read_csv(out / "results.csv")}
    # the median counts the trial that never got there as beyond the budget: none of 2
    assert rows["mcdags-sa"]["evaluations_to_optimum_median"] == ""
    assert rows["mcdags-sa"]["evaluations_to_optimum_median_reached"] == "150.0"
    assert rows["random"]["evaluations_to_optimum_median_reached"] == ""
    (speed,) = summary["statistics"]["speed"]["comparisons"]
    u, p = mann_whitney([np.inf, 150.0], [np.inf, np.inf])  # type: ignore[misc]
    assert speed["method"] == "random" and speed["u"] == u and speed["p"] == p
    assert speed["p_holm"] == holm([p])[0]
    assert rows["random"]["speed_p_holm"] == str(speed["p_holm"])
    md = (out / "results.md").read_text(encoding="utf-8")
    head = next(line for line in md.splitlines() if line.startswith("| Method"))
    assert "Evaluations to optimum: median (of reached)" in head
    ref_row = next(line for line in md.splitlines() if line.startswith("| MCDAGS+SA"))
    assert "| > budget (150) |" in ref_row
    other = next(line for line in md.splitlines() if line.startswith("| Random search"))
    assert "| > budget (–) |" in other


def test_a_trial_the_round_limit_ends_before_the_budget_is_flagged(
        tmp_path: pathlib.Path, caplog: pytest.LogCaptureFixture,
        experiment: tuple[pathlib.Path, dict[str, Any]]) -> None:
    src, _ = experiment
    assert "budget was not spent" not in (src / "results.md").read_text()  # budget ended them
    out = tmp_path / "out"
    with caplog.at_level("WARNING"):
        run_experiment(MULT, ["random"], 1, str(out), max_evaluations=BUDGET,
                       settings=["rounds=2", "samples_per_round=40"])
    b = best(out, "random", 0)
    assert b["stopped"] == "rounds" and b["evaluations"] < BUDGET
    line = (f"Random search (`random`): 1 of 1 trials ended at the round limit after "
            f"{b['evaluations']}–{b['evaluations']} of the {BUDGET} distinct evaluations")
    assert f"**Warning: the budget was not spent.** {line}" in (out / "results.md").read_text()
    assert any(line in r.getMessage() for r in caplog.records)


def test_a_variant_row_that_repeats_its_methods_runs_is_noted_and_an_early_stop_explained(
        tmp_path: pathlib.Path) -> None:
    out = tmp_path / "out"
    summary = run_experiment(MULT, ["mcdags-sa", "gp"], 2, str(out), max_evaluations=100,
                             variants="ours,paper", settings=["stop_reward=0.5"])
    md = (out / "results.md").read_text(encoding="utf-8")
    # GP reads none of the paper variant's settings (rollouts, climbing): the same runs
    assert ("**The same runs.** GP (paper settings) (`gp@paper`): each of its 2 trials is "
            "the run of `gp`") in md
    assert "(`mcdags-sa@paper`): each of" not in md  # MCDAGS reads them: different runs
    for k in range(2):
        assert best(out, "gp@paper", k)["tree"] == best(out, "gp", k)["tree"]
    # MCDAGS+SA reaches 0.5 before its first SA round: said so, without the budget advice
    (line,) = [w for w in summary["sa_warnings"] if w.startswith("MCDAGS+SA (`mcdags-sa`)")]
    assert "2 of 2 trials ran no SA round (all of them reached the stop reward first)" in line
    assert "give a larger max_evaluations" not in line
