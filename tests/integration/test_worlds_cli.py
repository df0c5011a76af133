"""``bt-search transfer`` and ``bt-search evaluate --calibration`` on the marine scenarios."""

from __future__ import annotations

import json
import pathlib

import pytest

from bt_search import api
from bt_search.cli import main
from marine_sim.task import MANUAL_TREE_TEXT

ROOT = pathlib.Path(__file__).resolve().parents[2]
FAMILY = str(ROOT / "scenarios" / "marine.yaml")
FIXED = str(ROOT / "scenarios" / "marine-fixed.yaml")
MULT = str(ROOT / "scenarios" / "multiplication.yaml")
RANDOM_WALK = MANUAL_TREE_TEXT.replace("[coverage]", "[random_walk]")


def test_transfer_pairs_the_tree_with_each_manual_design(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["transfer", RANDOM_WALK, "--scenarios", FAMILY, FIXED, "--episodes", "3",
                 "--executor", "serial", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["scenario"] for r in rows] == ["marine-default", "marine-fixed"]
    for r in rows:
        assert r["episodes"] == 3 and r["seed"] == 100000
        assert r["difference"] == pytest.approx(r["mean"] - r["manual_mean"])
        assert r["normalized"] == pytest.approx(r["mean"] / r["manual_mean"])
    fixed = api.evaluate(FIXED, RANDOM_WALK, episodes=3, runtime="fast")
    assert rows[1]["mean"] == fixed.mean and rows[1]["manual_mean"] == fixed.manual_mean


def test_the_manual_design_transfers_to_itself_exactly() -> None:
    (row,) = api.transfer(MANUAL_TREE_TEXT, [FIXED], episodes=2)
    assert row.difference == 0.0 and row.difference_sem == 0.0 and row.normalized == 1.0


def test_transfer_prints_a_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["transfer", MANUAL_TREE_TEXT, "--scenarios", FIXED, "--episodes", "2",
                 "--executor", "serial"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("| scenario |") and "| marine-fixed | 100000-100001 |" in out[2]
    assert "+0.00 ± 0.00 | 1.00 |" in out[2]


@pytest.mark.parametrize(("argv", "message"), [
    (["transfer", "[nope]", "--scenarios", FIXED], "nope"),
    (["transfer", MANUAL_TREE_TEXT, "--scenarios", FIXED, "missing.yaml"], "missing.yaml"),
    (["transfer", MANUAL_TREE_TEXT], "--scenarios"),
    (["evaluate", MULT, "? ( -> ( (0) [0] ) )", "--calibration", "--executor", "serial"],
     "does not report calibration"),
])
def test_bad_input_is_one_line_and_exit_2(argv: list[str], message: str,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_evaluate_reports_calibration_per_condition(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["evaluate", FAMILY, MANUAL_TREE_TEXT, "--episodes", "3", "--runtime", "fast",
                 "--executor", "serial", "--calibration"]) == 0
    cal = json.loads(capsys.readouterr().out)["calibration"]
    assert set(cal) == {"target_found", "mine_found", "is_armed", "object_found",
                        "likely_target_found"}
    for c in cal.values():
        assert 0 <= c["real"] <= c["fired"] and 0 <= c["located"] <= c["fired"]
        assert c["precision"] == (c["real"] / c["fired"] if c["fired"] else None)
        assert c["located_precision"] == (c["located"] / c["fired"] if c["fired"] else None)
    assert cal["likely_target_found"]["fired"] > 0


def test_real_and_located_are_one_where_navigation_is_exact() -> None:
    classic = str(ROOT / "scenarios" / "marine-classic.yaml")
    rows = api.calibration(classic, MANUAL_TREE_TEXT, episodes=3, executor="serial")
    assert any(r.fired for r in rows)
    for r in rows:
        assert r.located == r.real, r.condition


def test_transfer_of_several_trees_is_a_table_by_the_scenario_each_was_learned_on(
        tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Two runs learned on ``marine-fixed`` and one on the family: one row each scenario,
    each cell the mean over its trees of what ``transfer`` gives each tree alone."""
    trees = {"a": (MANUAL_TREE_TEXT, "marine-fixed"), "b": (RANDOM_WALK, "marine-fixed"),
             "c": (RANDOM_WALK, "marine-default")}
    files = []
    for name, (text, learned) in trees.items():
        path = tmp_path / f"{name}.json"
        path.write_text(json.dumps({"tree": text, "scenario": learned}), encoding="utf-8")
        files.append(str(path))
    common = ["--scenarios", FAMILY, FIXED, "--episodes", "2", "--executor", "serial"]
    assert main(["transfer", *files, *common, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    matrix = out["matrix"]
    assert [(m["learned_on"], m["trees"]) for m in matrix] == [("marine-fixed", 2),
                                                              ("marine-default", 1)]
    alone = {t: api.transfer(t, [FAMILY, FIXED], episodes=2) for t in (MANUAL_TREE_TEXT,
                                                                        RANDOM_WALK)}
    for j in range(2):
        both = [alone[MANUAL_TREE_TEXT][j], alone[RANDOM_WALK][j]]
        cell = matrix[0]["cells"][j]
        assert cell["normalized"] == pytest.approx(sum(r.normalized for r in both) / 2)
        assert cell["difference"] == pytest.approx(sum(r.difference for r in both) / 2)
        assert cell["normalized_sem"] is not None
        assert matrix[1]["cells"][j]["normalized_sem"] is None  # one tree: no spread
    assert main(["transfer", *files, *common]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "| learned on (trees) | marine-default | marine-fixed |"
    assert lines[2].startswith("| marine-fixed (2) | ") and lines[2].count("**") == 2
    assert lines[3].startswith("| marine-default (1) | **")
    # a tree that does not fit one of the scenarios: one line, before anything ran
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"tree": "? ( [nope] )"}), encoding="utf-8")
    assert main(["transfer", files[0], str(bad), *common]) == 2
    err = capsys.readouterr().err
    assert "nope" in err and len(err.strip().splitlines()) == 1


def test_several_trees_share_each_scenarios_run_of_the_manual_design(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """api.transfer_many: each tree's rows are exactly what transfer gives it alone, while
    each scenario's manual design runs once for all the trees (2 scenarios, 2 trees: 2
    manual runs and 4 tree runs, not 4 and 4)."""
    import bt_search.experiments.transfer as tr

    runs: list[str] = []
    real = tr.held_out

    def counted(task_id: str, params: object, text: str, *a: object, **k: object) -> object:
        runs.append(text)
        return real(task_id, params, text, *a, **k)  # type: ignore[arg-type]

    alone = [api.transfer(t, [FAMILY, FIXED], episodes=2) for t in (MANUAL_TREE_TEXT,
                                                                     RANDOM_WALK)]
    monkeypatch.setattr(tr, "held_out", counted)
    assert api.transfer_many([MANUAL_TREE_TEXT, RANDOM_WALK], [FAMILY, FIXED],
                             episodes=2) == alone
    assert len(runs) == 6
