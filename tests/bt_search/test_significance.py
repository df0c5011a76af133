"""The experiment's statistics: Holm's correction by hand, the bootstrap interval's edge
cases and determinism, the Mann–Whitney test against its exact distribution."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from bt_search.experiments.significance import compare, describe, holm, mann_whitney


def test_holm_matches_a_hand_computed_case() -> None:
    # sorted: 0.01 x 3 = 0.03; 0.03 x 2 = 0.06; 0.04 x 1 = 0.04 -> max(0.06, 0.04) = 0.06
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    # capped at 1, and monotone in the sorted order
    assert holm([0.5, 0.2, 0.9, 0.001]) == pytest.approx([1.0, 0.6, 1.0, 0.004])
    assert holm([0.02]) == [0.02]
    assert holm([]) == []


def test_describe_one_trial_equal_trials_and_none() -> None:
    one = describe([0.8])
    assert one == {"n": 1, "mean": 0.8, "sem": 0.0, "ci_low": None, "ci_high": None}
    same = describe([0.875, 0.875, 0.875])
    assert (same["ci_low"], same["ci_high"], same["sem"]) == (0.875, 0.875, 0.0)
    empty = describe([])
    assert empty["n"] == 0 and empty["mean"] is None and empty["ci_low"] is None
    assert describe([float("nan"), 1.0])["n"] == 1  # non-finite values are left out


def test_bootstrap_interval_is_deterministic_and_brackets_the_mean() -> None:
    values = [1.0, 0.875, 1.0, 1.0, 0.875, 0.75, 1.0, 0.9]
    a, b = describe(values), describe(list(values))
    assert a == b
    assert a["ci_low"] < a["mean"] < a["ci_high"]
    assert min(values) <= a["ci_low"] and a["ci_high"] <= max(values)
    assert a["sem"] == pytest.approx(np.std(values, ddof=1) / math.sqrt(len(values)))


def exact_two_sided_p(x: list[float], y: list[float]) -> float:
    """By enumeration: the share of splits of the pooled values whose U is at least as far
    from its mean as the observed one."""
    def u(a: list[float], b: list[float]) -> float:
        return sum(1.0 if ai > bj else 0.5 if ai == bj else 0.0 for ai in a for bj in b)

    pooled = x + y
    mean = len(x) * len(y) / 2
    observed = abs(u(x, y) - mean)
    hits = total = 0
    for idx in itertools.combinations(range(len(pooled)), len(x)):
        a = [pooled[i] for i in idx]
        b = [pooled[i] for i in range(len(pooled)) if i not in idx]
        total += 1
        hits += abs(u(a, b) - mean) >= observed - 1e-12
    return hits / total


def test_mann_whitney_is_exact_with_ties() -> None:
    x = [1.0, 0.875, 1.0, 1.0, 0.875]
    y = [0.625, 0.875, 0.625, 0.75, 0.625]
    result = mann_whitney(x, y)
    assert result is not None
    u, p = result
    assert u == 24.0  # 1.0 beats all five (3 x 5); each 0.875: 3 + 1 + a tie 0.5
    assert p == pytest.approx(exact_two_sided_p(x, y))
    assert mann_whitney(y, x) == (pytest.approx(25 - u), pytest.approx(p))


def test_mann_whitney_degenerate_cases() -> None:
    assert mann_whitney([1.0], [0.5, 0.6]) is None
    assert mann_whitney([0.5, 0.5], [0.5, 0.5, 0.5]) == (3.0, 1.0)


def test_compare_corrects_only_the_tests_made() -> None:
    samples = {"mcdags-sa": [1.0, 1.0, 0.9, 1.0, 0.95], "random": [0.6, 0.62, 0.6, 0.61, 0.6],
               "mcdags": [1.0, 0.9, 1.0, 0.95, 1.0], "mcts-sa": [0.7]}
    rows = compare(samples, "mcdags-sa")
    assert [r["method"] for r in rows] == ["random", "mcdags", "mcts-sa"]
    ps = [r["p"] for r in rows[:2]]
    assert [r["p_holm"] for r in rows[:2]] == pytest.approx(holm(ps))
    assert rows[0]["significant"] is True  # 5 against 5 apart: p = 2/252, x2 < 0.05
    assert rows[0]["p"] == pytest.approx(2 / 252)
    assert rows[1]["significant"] is False
    assert rows[2]["p"] is None and rows[2]["significant"] is None


def test_the_paired_test_is_scipys_wilcoxon_and_uses_the_pairing() -> None:
    from scipy import stats

    from bt_search.experiments.significance import compare_paired, wilcoxon_paired

    base = np.array([1.04, 1.10, 1.08, 1.00, 0.94, 1.09, 0.95, 1.02, 0.99, 0.93])
    shift = np.array([0.03, 0.02, 0.04, 0.01, 0.05, 0.02, 0.03, 0.06, 0.02, 0.01])
    w, p = wilcoxon_paired(base, base - shift)  # type: ignore[misc]
    exact = stats.wilcoxon(base, base - shift, method="exact")
    assert w == exact.statistic and p == pytest.approx(exact.pvalue)
    assert p < 0.01  # every pair moves the same way: paired, this is clear ...
    _u, p_unpaired = mann_whitney(base, base - shift)  # type: ignore[misc]
    assert p_unpaired > 0.2  # ... unpaired, the spread between seeds hides it
    assert wilcoxon_paired(base, base) == (0.0, 1.0)
    assert wilcoxon_paired([1.0], [0.0]) is None
    rows = compare_paired({"ref": dict(enumerate(base)),
                           "a": dict(enumerate(base - shift)),
                           "b": {k: v for k, v in enumerate(base + 0.0) if k < 5}}, "ref")
    assert [(r["method"], r["pairs"]) for r in rows] == [("a", 10), ("b", 5)]
    assert rows[0]["p"] == p and rows[1]["p"] == 1.0
    assert [r["p_holm"] for r in rows] == holm([p, 1.0])


def test_each_variant_row_is_tested_against_the_reference_in_its_own_settings() -> None:
    from bt_search.experiments.report import references

    methods = ["mcdags-sa", "mcdags-sa@paper", "mcdags", "mcdags@paper", "random@paper"]
    assert references(methods, "mcdags-sa") == {
        "mcdags-sa@paper": "mcdags-sa", "mcdags": "mcdags-sa",
        "mcdags@paper": "mcdags-sa@paper", "random@paper": "mcdags-sa@paper"}
    # no reference of the variant in the experiment: the experiment's own
    assert references(["mcdags-sa", "random@paper"], "mcdags-sa") == {
        "random@paper": "mcdags-sa"}
    samples = {"a": [1.0, 2.0, 3.0], "b": [1.5, 2.5, 3.5], "c": [9.0, 9.0, 9.5]}
    rows = compare(samples, "a", references={"b": "a", "c": "b"})
    assert [(r["method"], r["reference"]) for r in rows] == [("b", "a"), ("c", "b")]
    assert rows[1]["p"] == mann_whitney(samples["b"], samples["c"])[1]  # type: ignore[index]
