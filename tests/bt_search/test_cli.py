"""The command line, run for real in subprocesses: good paths and a corpus of bad inputs.

Every bad input must give exit status 2, one line on stderr naming the file, key path or
text position and what is allowed, no traceback, and no output folder left behind.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

import pytest

from bt_search.io.scenario_files import shipped_scenarios

ROOT = pathlib.Path(__file__).resolve().parents[2]
MULT = str(ROOT / "scenarios" / "multiplication.yaml")
GOOD_TREE = "? ( -> ( (0) [0] ) -> ( [1] ) )"


def run(*args: str, cwd: pathlib.Path | None = None) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "bt_search", *args], capture_output=True,
                          text=True, cwd=cwd or ROOT, env=env, timeout=300, check=False)


def scenario(tmp: pathlib.Path, text: str, name: str = "bad.yaml") -> str:
    path = tmp / name
    path.write_text(text, encoding="utf-8")
    return str(path)


BASE = "name: m\ntask: multiplication\n"
# (file text or None, extra args builder, expected fragment)
SCENARIO_CASES = [
    ("name: [\n", "YAML syntax error at line 2"),
    ("", "the file is empty"),
    ("just a string\n", "expected a mapping"),
    ("name: m\n", "task: required key is missing"),
    ("task: multiplication\n", "name: required key is missing"),
    ("name: m\ntask: marin\n", "did you mean 'marine'"),
    (BASE + "learning: {rounds: -3}\n", "learning.rounds: expected a positive integer, got -3"),
    (BASE + "learning: {rounds: 2.5}\n", "learning.rounds: expected a positive integer"),
    (BASE + "learning: {rounds: many}\n", "learning.rounds: expected a positive integer"),
    (BASE + "learning: {samples_per_round: 0}\n", "learning.samples_per_round"),
    (BASE + "learning: {uct_c: -1}\n", "learning.uct_c: expected a number >= 0"),
    (BASE + "learning: {method: mcdag}\n", "did you mean 'mcdags'"),
    (BASE + "learning: {sampels_per_round: 5}\n", "did you mean 'samples_per_round'"),
    (BASE + "learning: {shortcut_weight: 1.5}\n", "learning.shortcut_weight: expected a number in [0, 1]"),
    (BASE + "learning: {guarded_weight: -0.1}\n", "learning.guarded_weight: expected a number in [0, 1]"),
    (BASE + "learning: {incumbent_weight: 2}\n", "learning.incumbent_weight: expected a number in [0, 1]"),
    (BASE + "learning: {climb_literals: 5}\n", "learning.climb_literals: expected an integer in [0, 4]"),
    (BASE + "learning: {climb_evaluations: 0}\n", "learning.climb_evaluations: expected a positive integer"),
    (BASE + "learning: {max_seconds: 0}\n", "learning.max_seconds: expected a number > 0"),
    (BASE + "learning: {episodes_per_evaluation: 100000000}\n", "learning.episodes_per_evaluation"),
    (BASE + "learning: [1, 2]\n", "learning: expected a mapping"),
    (BASE + "evaluation: {episodes: -1}\n", "evaluation.episodes"),
    (BASE + "evaluation: {seed: x}\n", "evaluation.seed: expected an integer"),
    (BASE + "seed: -5\n", "seed: expected an integer in [0, 4294967295]"),
    (BASE + "colour: red\n", "colour: unknown key"),
    (BASE + "groups: []\n", "groups: expected a non-empty list"),
    (BASE + "groups: [{name: g, actions: []}]\n", "groups[0].actions: a group needs at least one"),
    (BASE + "groups: [{name: g, actions: [7]}]\n", "groups[0].actions[0]: unknown action '7'"),
    (BASE + "groups: [{name: g, actions: [1, 1]}]\n", "duplicate action '1'"),
    (BASE + "groups: [{name: g, actions: [1], conditions: [0, 0]}]\n", "duplicate condition '0'"),
    (BASE + "groups: [{name: g, actions: [1]}, {name: g, actions: [2]}]\n", "duplicate group name"),
    (BASE + "groups: [{name: g, actions: [1], colour: 2}]\n", "groups[0].colour: unknown key"),
    (BASE + "default_action: 6\ngroups: [{name: g, actions: [1]}]\n", "default_action: '6' is in no group"),
    (BASE + "task_params: {conditions: [0, -1]}\n", "task_params.conditions[1]"),
    (BASE + "task_params: {conditons: [0]}\n", "did you mean 'conditions'"),
    (BASE + "task_params: 5\n", "task_params: expected a mapping"),
]


@pytest.mark.parametrize(("text", "fragment"), SCENARIO_CASES)
def test_bad_scenario_files(tmp_path: pathlib.Path, text: str, fragment: str) -> None:
    path = scenario(tmp_path, text)
    out = tmp_path / "run"
    res = run("learn", path, "--out", str(out), "--quiet")
    assert res.returncode == 2, res.stderr
    assert fragment in res.stderr
    assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr
    assert path in res.stderr
    assert not out.exists()


TREE_CASES = [
    ("? ( [0]", "position 7: unbalanced brackets"),
    ("? ( [0] ) )", "position 10: unbalanced brackets: extra ')'"),
    ("! ( [0] )", "not-decorator '!' takes exactly one condition"),
    ("? ( [9] )", "unknown action '9'"),
    ("? ( -> ( (7) [1] ) )", "unknown condition '7'"),
    ("? ( )", "needs at least one child"),
    ("? ( [0 ] )", "unexpected token '[0'"),
]


@pytest.mark.parametrize(("tree", "fragment"), TREE_CASES)
def test_bad_literal_trees(tree: str, fragment: str) -> None:
    res = run("evaluate", MULT, tree, "--executor", "serial")
    assert res.returncode == 2, res.stderr
    assert fragment in res.stderr and "Traceback" not in res.stderr
    assert res.stderr.count("\n") == 1


XML_CASES = [
    ('<root BTCPP_format="4"><BehaviorTree ID="MainTree"><Parallel><a/></Parallel>'
     '</BehaviorTree></root>', "Parallel"),
    ('<root BTCPP_format="4"><BehaviorTree ID="MainTree"><Fallback>', "line 1"),
    ('<?xml version="1.0"?><!DOCTYPE x [<!ENTITY e "x">]><root/>', "DOCTYPE"),
]


@pytest.mark.parametrize(("xml", "fragment"), XML_CASES)
def test_bad_xml_files(tmp_path: pathlib.Path, xml: str, fragment: str) -> None:
    path = tmp_path / "tree.xml"
    path.write_text(xml, encoding="utf-8")
    res = run("show", str(path))
    assert res.returncode == 2, res.stderr
    assert fragment in res.stderr and str(path) in res.stderr and "Traceback" not in res.stderr


def test_bad_command_line_arguments(tmp_path: pathlib.Path) -> None:
    cases = [
        (["learn", str(tmp_path / "missing.yaml")], "missing.yaml: no such file"),
        (["learn", MULT, "--max-evaluations", "-5"], "--max-evaluations: expected a positive integer, got -5"),
        (["learn", MULT, "--rounds", "0"], "expected a positive integer, got 0"),
        (["learn", MULT, "--method", "best"], "invalid choice: 'best'"),
        (["learn", "--resume", str(tmp_path / "nope")], "no such folder"),
        (["learn", MULT, "--set", "shortcut_reset=-1"], "--set shortcut_reset=-1: "),
        (["learn", MULT, "--set", "nonsense=1"], "--set nonsense=1: "),
        (["learn", "--resume", str(tmp_path), "--set", "rounds=3"], "--set cannot change"),
        (["evaluate", MULT, str(tmp_path / "tree.txt")], "tree.txt: no such file"),
        (["evaluate", MULT, GOOD_TREE, "--episodes", "0"], "expected a positive integer"),
        (["frobnicate"], "invalid choice: 'frobnicate'"),
        (["validate", str(tmp_path)], "is a folder"),
    ]
    for argv, fragment in cases:
        res = run(*argv)
        assert res.returncode == 2, (argv, res.stderr)
        assert fragment in res.stderr, (argv, res.stderr)
        assert "Traceback" not in res.stderr


def test_out_folder_that_is_not_a_run_is_refused(tmp_path: pathlib.Path) -> None:
    (tmp_path / "stuff.txt").write_text("x")
    res = run("learn", MULT, "--out", str(tmp_path), "--max-evaluations", "10")
    assert res.returncode == 2 and "is not empty and is not a run" in res.stderr
    assert sorted(os.listdir(tmp_path)) == ["stuff.txt"]


def test_learn_writes_the_run_folder_and_refuses_to_overwrite(tmp_path: pathlib.Path) -> None:
    out = tmp_path / "run"
    res = run("learn", MULT, "--max-evaluations", "300", "--out", str(out), "--executor",
              "serial", "--quiet")
    assert res.returncode == 0, res.stderr
    names = set(os.listdir(out))
    assert {"best.json", "progress.jsonl", "convergence.png", "run.json", "checkpoint.json",
            "best.xml"} <= names
    best = json.loads((out / "best.json").read_text())
    assert {"tree", "reward", "method", "seed", "evaluations"} <= set(best)
    assert best["evaluations"] == 300 and best["method"] == "mcdags-sa"
    lines = (out / "progress.jsonl").read_text().splitlines()
    assert len(lines) == 300
    first = json.loads(lines[0])
    assert {"evaluation", "round", "phase", "reward", "best_reward", "tree"} <= set(first)
    assert max(json.loads(x)["reward"] for x in lines) == best["reward"]
    again = run("learn", MULT, "--max-evaluations", "300", "--out", str(out), "--quiet")
    assert again.returncode == 2 and "--resume" in again.stderr


def test_show_formats_and_evaluate_json() -> None:
    res = run("show", GOOD_TREE)
    assert res.returncode == 0 and res.stdout.splitlines()[0] == "?"
    res = run("show", GOOD_TREE, "--format", "btcpp")
    assert res.returncode == 0 and "ReactiveFallback" in res.stdout
    res = run("show", GOOD_TREE, "--format", "canonical")
    assert res.stdout.strip() == GOOD_TREE
    res = run("evaluate", MULT, GOOD_TREE, "--executor", "serial")
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout)
    assert data["mean"] == 10 / 16 and data["sem"] == 0.0 and data["episodes"] == 1


def test_validate_every_scenario() -> None:
    files = sorted(shipped_scenarios().values())
    assert len(files) >= 4
    res = run("validate", *files)
    assert res.returncode == 0, res.stderr
    assert res.stdout.count("ok: ") == len(files)
    by_default = run("validate")  # no argument: every shipped scenario, by name
    assert by_default.returncode == 0 and by_default.stdout.count("ok: ") == len(files)


def test_show_png_and_experiment_through_the_command_line(tmp_path: pathlib.Path) -> None:
    png = tmp_path / "tree.png"
    res = run("show", GOOD_TREE, "--out", str(png))
    assert res.returncode == 0, res.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    out = tmp_path / "exp"
    res = run("experiment", MULT, "--methods", "mcdags-sa,random", "--trials", "1",
              "--max-evaluations", "120", "--out", str(out), "--workers", "1",
              "--variants", "ours,paper")
    assert res.returncode == 0, res.stderr
    assert {"results.csv", "results.md", "convergence.png", "trials.png",
            "mcdags-sa@paper"} <= set(os.listdir(out))
    # the budget ends before the first SA round: the log says so
    assert "no SA round ran: MCDAGS+SA (`mcdags-sa`)" in res.stderr
    res = run("experiment", MULT, "--methods", "mcdags,nope", "--trials", "1", "--out",
              str(tmp_path / "exp2"))
    assert res.returncode == 2 and "nope" in res.stderr
    res = run("experiment", MULT, "--variants", "mine", "--trials", "1", "--out",
              str(tmp_path / "exp3"))
    assert res.returncode == 2 and "unknown variant 'mine'" in res.stderr


def test_learn_set_changes_a_learning_setting_and_the_run_records_it(
        tmp_path: pathlib.Path) -> None:
    out = tmp_path / "run"
    res = run("learn", MULT, "--out", str(out), "--json", "--max-evaluations", "60",
              "--set", "samples_per_round=20", "--set", "climb_literals=0",
              "--executor", "serial")
    assert res.returncode == 0, res.stderr
    learning = json.loads((out / "run.json").read_text())["scenario"]["learning"]
    assert learning["samples_per_round"] == 20 and learning["climb_literals"] == 0
    assert learning["max_evaluations"] == 60
    records = [json.loads(line) for line in (out / "progress.jsonl").read_text().splitlines()]
    # 20 samples a round (repeats cost no evaluation): at least 3 rounds for 60
    assert sum(r["round"] == 1 for r in records) <= 20 and records[-1]["round"] >= 3

