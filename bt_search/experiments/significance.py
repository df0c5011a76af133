"""The statistics of a comparison experiment's trials (scipy's tests; Holm's correction here).

Per method: the mean of the trials' values with its standard error and a 95% **percentile**
bootstrap interval of the mean (:func:`scipy.stats.bootstrap`, 10,000 resamples, drawn from a
generator seeded with :data:`BOOTSTRAP_SEED` afresh for each method, so an interval depends
on that method's values only and the report is the same on every run). Percentile, not BCa:
BCa's acceleration is a jackknife over the trials, undefined (NaN) when they tie as the
multiplication task's rewards do, and at 10 trials the two barely differ. One trial has no
interval (None); equal values give the point interval.

Against a reference method (the experiment's ``mcdags-sa``, else its first method): the
two-sided Mann–Whitney U test of the two methods' trials (:func:`scipy.stats.mannwhitneyu`)
with its p-value from the permutation distribution of U (exact, over every split of the
pooled trials when there are at most :data:`PERMUTATIONS`, as for 8 against 8 trials; else
that many seeded random splits: 10 against 10 has 184,756, and the p-value's Monte Carlo
error is then below 0.002 at p = 0.05). Unlike the normal approximation, this is exact with
ties, which the tasks' rewards have.
A method with fewer than two trials, or the reference with fewer than two, is not tested
(p None). The p-values are Holm-corrected (:func:`holm`) across the comparisons made.
``references`` may name each method's own reference instead (an experiment's settings
variants: each row against the reference method in the same settings).

Paired (:func:`compare_paired`): trial *k* of every method learns with the same seed, so
the trials of two methods pair up by seed, and methods that share their first rounds (MCDAGS
and MCDAGS+SA until the first SA round) are strongly correlated. The two-sided Wilcoxon
signed-rank test of the seed-paired differences (:func:`scipy.stats.wilcoxon`, zero
differences dropped, p-value from the sign-flip distribution: exact for up to 14 non-zero
pairs, 2^14 = 16,384 flips) uses that pairing, which the Mann–Whitney test ignores; it
is Holm-corrected separately across its own comparisons.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = ["ALPHA", "BOOTSTRAP_SEED", "compare", "compare_paired", "describe", "holm",
           "mann_whitney", "wilcoxon_paired"]

ALPHA = 0.05
"""The significance level of the report's "yes/no" column (on Holm-corrected p-values)."""
CONFIDENCE = 0.95
RESAMPLES = 10_000
BOOTSTRAP_SEED = 20_210_530
"""Seeds each method's bootstrap generator (a fixed number: the report is deterministic)."""
PERMUTATIONS = 20_000
PERMUTATION_SEED = 0x3A11
BOOTSTRAP_METHOD = "percentile"
TEST = "Mann-Whitney U, two-sided, permutation p-value (exact up to 20,000 splits)"
PAIRED_TEST = "Wilcoxon signed-rank on seed-paired trials, two-sided, sign-flip p-value"


def describe(values: Sequence[float]) -> dict[str, Any]:
    """``n``, ``mean``, ``sem`` (ddof 1; 0 for one value) and the bootstrap interval
    ``ci_low``, ``ci_high`` of the mean (None for fewer than two values; see the module
    docstring). All None but ``n`` when there are no values."""
    from scipy import stats

    arr = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    out: dict[str, Any] = {"n": len(arr), "mean": None, "sem": None, "ci_low": None,
                           "ci_high": None}
    if not len(arr):
        return out
    out["mean"] = float(arr.mean())
    out["sem"] = float(arr.std(ddof=1) / math.sqrt(len(arr))) if len(arr) > 1 else 0.0
    if len(arr) < 2:
        return out
    if np.all(arr == arr[0]):
        out["ci_low"] = out["ci_high"] = float(arr[0])
        return out
    res = stats.bootstrap((arr,), np.mean, n_resamples=RESAMPLES, confidence_level=CONFIDENCE,
                          method=BOOTSTRAP_METHOD, rng=np.random.default_rng(BOOTSTRAP_SEED))
    out["ci_low"] = float(res.confidence_interval.low)
    out["ci_high"] = float(res.confidence_interval.high)
    return out


def mann_whitney(x: Sequence[float], y: Sequence[float]) -> tuple[float, float] | None:
    """(U of ``x``, two-sided permutation p-value) of the Mann–Whitney U test, or None when
    either sample has fewer than two values. Identical samples give p = 1."""
    from scipy import stats

    a, b = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if len(a) < 2 or len(b) < 2:
        return None
    pooled = np.concatenate([a, b])
    if np.all(pooled == pooled[0]):  # no ordering at all: U is its mean, nothing to see
        return float(len(a) * len(b) / 2), 1.0
    method = stats.PermutationMethod(n_resamples=PERMUTATIONS,
                                     rng=np.random.default_rng(PERMUTATION_SEED))
    res = stats.mannwhitneyu(a, b, alternative="two-sided", method=method)
    return float(res.statistic), float(min(1.0, res.pvalue))


def wilcoxon_paired(x: Sequence[float], y: Sequence[float]) -> tuple[float, float] | None:
    """(W, two-sided sign-flip p-value) of the Wilcoxon signed-rank test of the pairs
    ``(x[i], y[i])``, zero differences dropped; None for fewer than two pairs. No non-zero
    difference gives p = 1 (nothing to rank)."""
    from scipy import stats

    a, b = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if len(a) != len(b):
        raise ValueError("wilcoxon_paired: the two samples must pair up")
    if len(a) < 2:
        return None
    if np.all(a == b):
        return 0.0, 1.0
    method = stats.PermutationMethod(n_resamples=PERMUTATIONS,
                                     rng=np.random.default_rng(PERMUTATION_SEED))
    res = stats.wilcoxon(a, b, zero_method="wilcox", alternative="two-sided", method=method)
    return float(res.statistic), float(min(1.0, res.pvalue))


def compare_paired(samples: Mapping[str, Mapping[int, float]], reference: str,
                   alpha: float = ALPHA,
                   references: Mapping[str, str] | None = None) -> list[dict[str, Any]]:
    """As :func:`compare`, with :func:`wilcoxon_paired` on the trials the reference and each
    method both have (``samples``: per method, value by trial number): dicts with
    ``method``, ``reference``, ``pairs``, ``w``, ``p``, ``p_holm``, ``significant``."""
    rows: list[dict[str, Any]] = []
    for method, values in samples.items():
        ref = _reference_of(method, reference, references)
        if ref is None:
            continue
        base = samples[ref]
        common = sorted(set(base) & set(values))
        test = wilcoxon_paired([base[k] for k in common], [values[k] for k in common])
        rows.append({"method": method, "reference": ref, "pairs": len(common),
                     "w": None if test is None else test[0],
                     "p": None if test is None else test[1], "p_holm": None,
                     "significant": None})
    return _corrected(rows, alpha)


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm's step-down adjusted p-values, in the order given: sorted ascending, the i-th
    (from 0) of m is ``max over j <= i of min(1, (m - j) p_(j))``. Rejecting where the
    adjusted p is at most alpha controls the family-wise error rate at alpha."""
    m = len(pvalues)
    order = sorted(range(m), key=lambda i: pvalues[i])
    out = [0.0] * m
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * pvalues[i]))
        out[i] = running
    return out


def compare(samples: Mapping[str, Sequence[float]], reference: str,
            alpha: float = ALPHA,
            references: Mapping[str, str] | None = None) -> list[dict[str, Any]]:
    """The reference method against each other method of ``samples`` (in their order): one
    dict each with ``method``, ``reference``, ``u``, ``p``, ``p_holm`` and ``significant``
    (``p_holm <= alpha``); the untestable ones (too few trials) have None for the last four
    and do not count towards Holm's m."""
    rows: list[dict[str, Any]] = []
    for method, values in samples.items():
        ref = _reference_of(method, reference, references)
        if ref is None:
            continue
        test = mann_whitney(samples[ref], values)
        rows.append({"method": method, "reference": ref,
                     "u": None if test is None else test[0],
                     "p": None if test is None else test[1], "p_holm": None,
                     "significant": None})
    return _corrected(rows, alpha)


def _corrected(rows: list[dict[str, Any]], alpha: float) -> list[dict[str, Any]]:
    """``rows`` with ``p_holm`` and ``significant`` set over the tested ones (p not None)."""
    tested = [r for r in rows if r["p"] is not None]
    for r, p in zip(tested, holm([r["p"] for r in tested]), strict=True):
        r["p_holm"] = p
        r["significant"] = bool(p <= alpha)
    return rows


def _reference_of(method: str, reference: str,
                  references: Mapping[str, str] | None) -> str | None:
    """What ``method`` is tested against: ``references[method]`` when given (None when
    absent: not tested), else ``reference``; never itself."""
    ref = reference if references is None else references.get(method)
    return None if ref == method else ref
