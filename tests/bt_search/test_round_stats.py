"""The learner's round records and the figures read from them (what SA rounds did)."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
from functools import cache

import pytest

from bt_search.api import as_scenario
from bt_search.experiments.round_stats import (
    format_rounds_table,
    round_record,
    summarise_rounds,
)
from bt_search.search.learner import Learner, is_sa_round

ROOT = pathlib.Path(__file__).resolve().parents[2]
MULT = str(ROOT / "scenarios" / "multiplication.yaml")


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bt_search", *args], capture_output=True,
                          text=True, timeout=600, check=False,
                          env=dict(os.environ, PYTHONPATH=str(ROOT)))


@cache
def _rounds(shortcut_reset: int) -> tuple[list[dict[str, object]], int]:
    """The round records of a short multiplication learn in the paper's plain settings."""
    sc = as_scenario("multiplication").with_seed(0)
    sc = sc.with_learning(sc.learning.replace(
        max_evaluations=2500, rounds=1000, samples_per_round=100, initial_mcdags_rounds=2,
        sa_iterations=100, sa_patience=20, shortcut_reset=shortcut_reset, climb_literals=0,
        length_bias=0.0, guarded_weight=0.0, incumbent_weight=0.0))
    seen: list[dict[str, object]] = []
    result = Learner(sc, on_round=seen.append).run()
    return seen, result.evaluations


def test_round_records_say_what_each_round_searched_spent_and_cleared() -> None:
    records, total = _rounds(1)
    assert len(records) > 6
    for i, r in enumerate(records, start=1):
        assert r["round"] == i
        assert r["search"] in ("mcdags", "sa")
        if r["search"] == "sa":  # SA runs only in its rounds (else it falls back)
            assert is_sa_round(i, 2)
        if r["reset"]:
            assert r["shortcuts"] == 0
        if i > 1:
            assert r["best_before"] == records[i - 2]["best_reward"]
    assert any(r["search"] == "sa" for r in records)
    assert any(r["reset"] for r in records)
    # every distinct evaluation belongs to one round, except the improvement reference's
    assert 0 <= total - sum(int(r["distinct"]) for r in records) <= 1  # type: ignore[call-overload]


def test_longer_epochs_are_seen_in_the_round_figures() -> None:
    """``shortcut_reset`` sets how many rounds without progress an epoch lasts: the figures
    read from the records must see fewer resets and more search rounds per epoch."""
    short = summarise_rounds([[round_record(r) for r in _rounds(1)[0]]])
    long = summarise_rounds([[round_record(r) for r in _rounds(4)[0]]])
    assert short["resets"] > long["resets"]
    assert long["epoch_search_rounds"] > short["epoch_search_rounds"]


def _r(search: str, distinct: int, before: float | None, after: float,
       reset: bool = False) -> dict[str, object]:
    return {"search": search, "distinct": distinct, "best_before": before,
            "best_reward": after, "reset": reset}


def test_the_round_figures_by_hand() -> None:
    one = [_r("mcdags", 100, None, 0.5), _r("mcdags", 100, 0.5, 0.6),
           _r("sa", 50, 0.6, 0.7), _r("mcdags", 100, 0.7, 0.7),
           _r("sa", 50, 0.7, 0.7, reset=True), _r("mcdags", 100, 0.7, 0.7, reset=True)]
    two = [_r("mcdags", 100, None, 0.2), _r("sa", 100, 0.2, 0.2, reset=True)]
    s = summarise_rounds([one, two])
    assert s["sa_rounds"] == 3
    assert s["sa_improved"] == 1
    assert s["sa_share"] == pytest.approx(200 / 700)
    assert s["sa_reset"] == 2
    assert s["resets"] == 3
    assert s["epoch_search_rounds"] == pytest.approx((3 + 1 + 1) / 3)
    table = format_rounds_table([("mcdags-sa", s)])
    assert "| mcdags-sa | 3 | 1 | 29% | 3 (2) | 1.67 |" in table


def test_no_rounds_no_figures() -> None:
    s = summarise_rounds([])
    assert s["sa_rounds"] == 0 and s["sa_share"] == 0.0 and s["epoch_search_rounds"] is None


def test_bench_search_prints_what_the_sa_rounds_did_and_reads_older_trials(
        tmp_path: pathlib.Path) -> None:
    out = tmp_path / "b"
    args = ("--search", "--methods", "mcdags-sa", "--seeds", "1", "--max-evaluations", "600",
            "--target", "1.0", "--workers", "1", "--out", str(out), "--set",
            "samples_per_round=100", "--set", "initial_mcdags_rounds=1", "--set",
            "sa_iterations=50", "--set", "climb_literals=0")
    res = run_cli("bench", MULT, *args)
    assert res.returncode == 0, res.stderr
    head, _, sa_table = res.stdout.partition("What the SA rounds did")
    assert "| mcdags-sa | 0/1 |" in head
    row = next(line for line in sa_table.splitlines() if line.startswith("| mcdags-sa |"))
    sa_rounds = int(row.split("|")[2])
    kept = json.loads((out / "trials" / "mcdags-sa-seed0.json").read_text())
    assert sa_rounds == sum(r["search"] == "sa" for r in kept["rounds"]) > 0
    # a trial kept before rounds were recorded still reads, without the SA table
    del kept["rounds"]
    (out / "trials" / "mcdags-sa-seed0.json").write_text(json.dumps(kept), encoding="utf-8")
    res = run_cli("bench", MULT, *args)
    assert res.returncode == 0, res.stderr
    assert "| mcdags-sa | 0/1 |" in res.stdout and "SA rounds" not in res.stdout
