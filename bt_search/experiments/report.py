"""The report of a comparison experiment, written from its folder alone (``plot_only``
needs nothing else): ``results.csv`` and ``results.md`` (one row per method), ``trials.csv``
(one row per trial), ``convergence.png``, ``trials.png``, and the keys ``statistics``,
``trial_rounds`` and ``sa_warnings`` of ``experiment.json``.

The statistics (:mod:`bt_search.experiments.significance`) are on the trials' held-out
normalized reward, else (no manual design) their held-out reward, else their training
reward (:data:`MEASURES`; the report names which): per method a bootstrap interval, and
:data:`REFERENCE` against every other method, Holm-corrected. Each trial records the rounds
of each search it ran (``mcdags_rounds``, ``sa_rounds``, ``round_phases``); a method with SA
of which a trial ran no SA round is warned about in the report and the log, since such a
trial is a run without SA (MCDAGS+SA's then equal MCDAGS's).

A trial's *final reward* is its answer's f(b) on the trial's training seeds (the answer of
:func:`~bt_search.search.summary.summarise_run`: the tree chosen on validation worlds when
the scenario sets ``learning.validation_episodes``, else the search's best). *Normalized* is
the answer's held-out mean over the manual design's on the same worlds. The curves are the
best training reward so far, divided by the manual design's f(b) on each trial's training
seeds when the task has one. For a task with a known optimal tree (multiplication: 1.0)
the tables count the trials whose answer reaches it, and the *evaluations to the optimum*
of each trial: the first evaluation at which its best training reward reaches the optimum
(read off its curve), infinite for a trial that never does. Their median counts those
trials as beyond the budget (no survivor bias: a method that fails half its trials has no
finite median), and :data:`REFERENCE` is tested against every other method on them as on
the rewards (Mann-Whitney ranks every unreached trial last, tied; statistics key
``speed``), so a claim "reaches the optimum sooner" has its p-value too.
"""

from __future__ import annotations

import csv
import io
import json
import logging
import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from bt_search.errors import UserInputError
from bt_search.evaluation.evaluator import held_out
from bt_search.evaluation.stats import standard_error
from bt_search.experiments import claims, significance
from bt_search.experiments.results_text import REFERENCE, TRIALS_PNG, markdown
from bt_search.experiments.trial_checks import (
    round_limit_warnings,
    sa_warnings,
    same_run_notes,
)
from bt_search.io.files import atomic_write_bytes, atomic_write_json, atomic_write_text, read_jsonl
from bt_search.io.plots import (
    convergence_comparison_png,
    display_name,
    row_key,
    split_row_key,
    trials_strip_png,
)
from bt_search.io.run_folder import BEST, PROGRESS
from bt_search.scenario.loader import Scenario, scenario_from_mapping

log = logging.getLogger(__name__)

EXPERIMENT = "experiment.json"
RESULTS_CSV = "results.csv"
RESULTS_MD = "results.md"
TRIALS_CSV = "trials.csv"
CONVERGENCE = "convergence.png"
OPTIMUM_TOLERANCE = 1e-9
"""A reward within this of the optimum counts as reaching it."""


def trial_folder(out: str, method: str, trial: int) -> str:
    """The run folder of ``method``'s trial ``trial`` in the experiment folder ``out``."""
    return os.path.join(out, method, f"trial-{trial}")


_ROW_FIELDS = ("method", "name", "trials", "reward_mean", "reward_sem", "reward_median",
               "reward_best", "evaluations_mean", "heldout_mean", "heldout_sem",
               "normalized_mean", "normalized_sem", "normalized_median", "normalized_best",
               "optimum", "reached_optimum", "statistic", "stat_mean", "stat_sem", "ci_low",
               "ci_high", "reference", "p", "p_holm", "significant", "mcdags_rounds_mean",
               "sa_rounds_mean", "sa_rounds_min", "search_rounds_mean",
               "evaluations_to_optimum_median", "evaluations_to_optimum_median_reached",
               "speed_p", "speed_p_holm", "speed_significant", "paired_p", "paired_p_holm",
               "paired_significant")
_TRIAL_FIELDS = ("method", "trial", "seed", "reward", "evaluations", "stopped", "heldout_mean",
                 "manual_reward", "normalized_reward", "normalized", "reached_optimum",
                 "search_best_reward", "validation_reward", "seconds", "tree", "mcdags_rounds",
                 "sa_rounds", "variant", "evaluations_to_optimum")
MEASURES = (("normalized", "held-out normalized reward"),
            ("heldout_mean", "held-out reward"),
            ("reward", "training reward (no held-out evaluation)"))
"""What the statistics are computed on: the first of these every finished trial has."""


def _stats(values: Sequence[float | None]) -> dict[str, float | None]:
    """Mean, standard error, median and best of the finite values (all None if none)."""
    arr = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if not len(arr):
        return {"mean": None, "sem": None, "median": None, "best": None}
    return {"mean": float(arr.mean()), "sem": standard_error(arr), "median": float(np.median(arr)),
            "best": float(arr.max())}


def _load_trials(out: str, methods: Sequence[str],
                 trials: int) -> tuple[dict[str, list[dict[str, Any]]], list[str]]:
    found: dict[str, list[dict[str, Any]]] = {m: [] for m in methods}
    missing: list[str] = []
    for m in methods:
        for k in range(trials):
            path = os.path.join(trial_folder(out, m, k), BEST)
            try:
                with open(path, encoding="utf-8") as f:
                    best = json.load(f)
            except FileNotFoundError:
                missing.append(f"{m}/trial-{k}")
                continue
            except (OSError, ValueError) as e:
                raise UserInputError(f"{path}: unreadable: {e}") from None
            best["folder"] = os.path.dirname(path)
            found[m].append(best)
    return found, missing


def _optimum(sc: Scenario, spec: Mapping[str, Any]) -> float | None:
    """The reward of the task's known optimal tree, if the task offers one."""
    make = getattr(sc.task, "optimal_tree", None)
    tree = make() if callable(make) else None
    if tree is None:
        return None
    ho = held_out(sc.task_id, sc.task_params, str(tree), int(spec["heldout_episodes"]),
                  int(spec["heldout_seed"]))
    return float(ho["mean"])


def _evaluations_to(curve: tuple[np.ndarray, np.ndarray], optimum: float) -> float:
    """The first evaluation of ``curve`` at which the best reward reaches ``optimum``
    (``math.inf`` if it never does)."""
    xs, ys = curve
    hit = np.flatnonzero(ys >= optimum - OPTIMUM_TOLERANCE)
    return float(xs[hit[0]]) if len(hit) else math.inf


def _median_or_none(values: Sequence[float]) -> float | None:
    """The median of ``values``, None when there are none or it is infinite."""
    m = float(np.median(values)) if len(values) else math.inf
    return m if math.isfinite(m) else None


def _reached(best: Mapping[str, Any], optimum: float | None) -> bool | None:
    """Does the trial's answer reach the optimum (None when the task has none)?"""
    return None if optimum is None else bool(best["reward"] >= optimum - OPTIMUM_TOLERANCE)


def _method_row(method: str, bests: Sequence[Mapping[str, Any]],
                optimum: float | None) -> dict[str, Any]:
    reward = _stats([b["reward"] for b in bests])
    heldout = _stats([b.get("heldout_mean") for b in bests])
    normalized = _stats([b.get("normalized") for b in bests])
    evaluations = _stats([float(b["evaluations"]) for b in bests])
    row: dict[str, Any] = {
        "method": method, "name": display_name(method), "trials": len(bests),
        "reward_mean": reward["mean"], "reward_sem": reward["sem"],
        "reward_median": reward["median"], "reward_best": reward["best"],
        "evaluations_mean": evaluations["mean"],
        "heldout_mean": heldout["mean"], "heldout_sem": heldout["sem"],
        "normalized_mean": normalized["mean"], "normalized_sem": normalized["sem"],
        "normalized_median": normalized["median"], "normalized_best": normalized["best"],
        "optimum": optimum, "reached_optimum": None,
    }
    if optimum is not None:
        row["reached_optimum"] = sum(bool(_reached(b, optimum)) for b in bests)
        to = [float(b["evaluations_to_optimum"]) for b in bests]
        row["evaluations_to_optimum_median"] = _median_or_none(to)
        row["evaluations_to_optimum_median_reached"] = _median_or_none(
            [x for x in to if math.isfinite(x)])
    for what in ("mcdags_rounds", "sa_rounds"):
        counts = [b[what] for b in bests if isinstance(b.get(what), int)]
        if counts and len(counts) == len(bests):
            row[f"{what}_mean"] = float(np.mean(counts))
            if what == "sa_rounds":
                row["sa_rounds_min"] = min(counts)
    phases = [b["round_phases"] for b in bests if isinstance(b.get("round_phases"), dict)]
    if phases and len(phases) == len(bests):  # rounds of the method's own search (not SA)
        row["search_rounds_mean"] = float(np.mean(
            [sum(n for p, n in ph.items() if p != "sa") for ph in phases]))
    return row


def _add_statistics(rows: Sequence[dict[str, Any]], stats: Mapping[str, Any]) -> None:
    speed = stats["speed"]["comparisons"] if stats.get("speed") else []
    tests = {prefix: {c["method"]: c for c in comparisons} for prefix, comparisons in
             (("", stats["comparisons"]), ("paired_", stats.get("paired_comparisons", [])),
              ("speed_", speed))}
    for row in rows:
        d = stats["methods"][row["method"]]
        row.update(statistic=stats["measure"], stat_mean=d["mean"], stat_sem=d["sem"],
                   ci_low=d["ci_low"], ci_high=d["ci_high"],
                   reference=stats.get("references", {}).get(row["method"]))
        for prefix, by_method in tests.items():  # p, p_holm, significant of each test
            test = by_method.get(row["method"], {})
            row.update({f"{prefix}{k}": test.get(k) for k in ("p", "p_holm", "significant")})


def _measure(found: Mapping[str, Sequence[Mapping[str, Any]]]) -> tuple[str, str]:
    """(key, label) of :data:`MEASURES`: the first value every finished trial has."""
    bests = [b for bs in found.values() for b in bs]
    for key, label in MEASURES:
        if bests and all(isinstance(b.get(key), int | float) for b in bests):
            return key, label
    return MEASURES[-1]


def reference_of(methods: Sequence[str]) -> str:
    """The method every other is tested against: :data:`REFERENCE`, else the first given."""
    return REFERENCE if REFERENCE in methods else methods[0]


def references(methods: Sequence[str], reference: str) -> dict[str, str]:
    """What each method but ``reference`` is tested against: in a settings variant, the
    reference method in the same variant (``mcdags@paper`` against ``mcdags-sa@paper``), and
    that one against ``reference`` itself (what the scenario's own settings add)."""
    base = split_row_key(reference)[0]
    out = {}
    for m in methods:
        own = row_key(base, split_row_key(m)[1])
        if m != reference:
            out[m] = own if own in methods and own != m else reference
    return out


def statistics(found: Mapping[str, Sequence[Mapping[str, Any]]],
               methods: Sequence[str]) -> dict[str, Any]:
    """The experiment's statistics (:mod:`bt_search.experiments.significance`): what they are
    on, each method's mean, s.e. and bootstrap interval, and the tests of the reference
    method against each other one, Holm-corrected."""
    key, label = _measure(found)
    samples = {m: [float(b[key]) for b in found[m]
                   if isinstance(b.get(key), int | float) and math.isfinite(b[key])]
               for m in methods}
    reference = reference_of(methods)
    refs = references(methods, reference)
    speed = None
    if all("evaluations_to_optimum" in b for bs in found.values() for b in bs):
        speed = {"measure": "evaluations_to_optimum",
                 "label": "evaluations to the optimum (never: ranked last)",
                 "comparisons": significance.compare(
                     {m: [float(b["evaluations_to_optimum"]) for b in found[m]]
                      for m in methods}, reference, references=refs)}
    return {
        "measure": key, "label": label,
        "bootstrap": {"method": significance.BOOTSTRAP_METHOD,
                      "confidence": significance.CONFIDENCE,
                      "resamples": significance.RESAMPLES, "seed": significance.BOOTSTRAP_SEED},
        "methods": {m: {**significance.describe(v), "values": v} for m, v in samples.items()},
        "reference": reference, "reference_is_default": reference == REFERENCE,
        "test": significance.TEST, "correction": "holm", "alpha": significance.ALPHA,
        "references": refs,
        "comparisons": significance.compare(samples, reference, references=refs),
        "paired_test": significance.PAIRED_TEST,
        "paired_comparisons": significance.compare_paired(
            {m: {int(b["trial"]): float(b[key]) for b in found[m]
                 if isinstance(b.get(key), int | float) and math.isfinite(b[key])}
             for m in methods}, reference, references=refs),
        "speed": speed,
    }


def _csv(rows: Sequence[Mapping[str, Any]], fields: Sequence[str]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(fields), extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for row in rows:
        w.writerow({k: "" if row.get(k) is None else row[k] for k in fields})
    return buf.getvalue()


CURVE = "curve.csv"
"""A finished trial's best-so-far curve, beside its ``best.json``: ``evaluation,best_reward``
at the trial's first evaluation, wherever the best reward changes, and at its last
evaluation (the curve is a step function, so these points are all of it). Written from the
trial's log by every report, so a results folder may drop the logs (``progress.jsonl``, the
bulk of its size) and still be re-plotted, and resumed elsewhere: a trial with a
``best.json`` is finished and is not run again."""


def trial_curve(folder: str) -> tuple[np.ndarray, np.ndarray]:
    """The best-so-far curve of the finished trial in ``folder`` (evaluations, rewards): from
    its log when it has one (writing :data:`CURVE` from it), else from :data:`CURVE`."""
    log_path, curve_path = os.path.join(folder, PROGRESS), os.path.join(folder, CURVE)
    if os.path.exists(log_path):
        records, _ = read_jsonl(log_path)
        points = [(int(r["evaluation"]), float(r["best_reward"])) for k, r in
                  enumerate(records) if k in (0, len(records) - 1)
                  or r["best_reward"] != records[k - 1]["best_reward"]]
        text = "evaluation,best_reward\n" + "".join(f"{x},{y!r}\n" for x, y in points)
        if _read_text(curve_path) != text:  # a re-plot leaves an up-to-date file alone
            atomic_write_text(curve_path, text)
    else:
        try:
            with open(curve_path, encoding="utf-8") as f:
                rows = list(csv.DictReader(f))
            points = [(int(r["evaluation"]), float(r["best_reward"])) for r in rows]
        except FileNotFoundError:
            raise UserInputError(f"{folder}: a finished trial without {PROGRESS} or {CURVE}; "
                                 "its curve cannot be drawn") from None
        except (OSError, ValueError, KeyError) as e:
            raise UserInputError(f"{curve_path}: unreadable: {e}") from None
    return (np.asarray([x for x, _ in points], dtype=float),
            np.asarray([y for _, y in points], dtype=float))


def _read_text(path: str) -> str | None:
    try:
        with open(path, encoding="utf-8") as f:
            return f.read()
    except OSError:
        return None


def write_summary(out: str, spec: Mapping[str, Any], methods: Sequence[str],
                  trials: int) -> dict[str, Any]:
    """Write results.csv, results.md, trials.csv and convergence.png from the trial folders."""
    sc = scenario_from_mapping(spec["scenario"], spec["source"])
    has_manual = sc.task.manual_tree is not None
    optimum = _optimum(sc, spec)
    found, missing = _load_trials(out, methods, trials)
    raw = {b["folder"]: trial_curve(b["folder"]) for bs in found.values() for b in bs}
    if optimum is not None:
        for bs in found.values():
            for b in bs:
                b["evaluations_to_optimum"] = _evaluations_to(raw[b["folder"]], optimum)
    if missing:
        log.warning("%d trials not finished: %s", len(missing), ", ".join(missing))
    rows = [_method_row(m, found[m], optimum) for m in methods]
    stats = statistics(found, methods)
    _add_statistics(rows, stats)
    warnings = sa_warnings(found, sc.learning)
    for w in warnings:
        log.warning("no SA round ran: %s", w)
    short = round_limit_warnings(found, spec.get("max_evaluations"))
    for w in short:
        log.warning("budget not spent: %s", w)
    same = same_run_notes(found, raw)
    for w in same:
        log.info("the same runs: %s", w)
    trial_rows = []
    for m in methods:
        for b in found[m]:
            row = dict(b)
            row["reached_optimum"] = _reached(b, optimum)
            if not math.isfinite(row.get("evaluations_to_optimum", 0.0)):
                row["evaluations_to_optimum"] = None  # never reached: an empty cell
            trial_rows.append(row)
    files = {"results_csv": os.path.join(out, RESULTS_CSV),
             "results_md": os.path.join(out, RESULTS_MD),
             "trials_csv": os.path.join(out, TRIALS_CSV),
             "convergence_png": os.path.join(out, CONVERGENCE),
             "trials_png": os.path.join(out, TRIALS_PNG)}
    atomic_write_text(files["results_csv"], _csv(rows, _ROW_FIELDS))
    atomic_write_text(files["trials_csv"], _csv(trial_rows, _TRIAL_FIELDS))
    claims_md, claims_json = claims.report(spec, stats)
    atomic_write_text(files["results_md"], markdown(sc, spec, rows, has_manual, optimum,
                                                     missing, stats, found, warnings,
                                                     methods[0], short, same) + claims_md)
    _record_results(out, stats, found, warnings, claims_json)
    atomic_write_bytes(files["trials_png"], trials_strip_png(
        {m: d["values"] for m, d in stats["methods"].items()},
        title=f"{sc.name}: one point per trial", ylabel=stats["label"],
        intervals={m: None if d["ci_low"] is None else (d["ci_low"], d["ci_high"])
                   for m, d in stats["methods"].items()},
        reference=(1.0, "manual design") if stats["measure"] == "normalized" else
        None if optimum is None else (optimum, f"optimum ({optimum:#.3g})")))
    normalize = has_manual and all(b.get("manual_reward") for bs in found.values() for b in bs)
    if has_manual and not normalize:
        log.warning("a trial has no manual-design reward: the curves are not normalized")
    curves = {m: [(raw[b["folder"]][0], raw[b["folder"]][1]
                   / (float(b["manual_reward"]) if normalize else 1.0))
                  for b in found[m]] for m in methods}
    n = max((len(v) for v in found.values()), default=0)
    ylabel = ("best reward so far ÷ manual design's reward\n(training seeds; 1.0 = manual design)"
              if normalize else "best reward so far, f(b)\n(mean episode return, training seeds)")
    png = convergence_comparison_png(
        curves, title=f"{sc.name}: mean ± standard error over {n} trial{'s' if n != 1 else ''}",
        ylabel=ylabel, manual=normalize, optimum=None if normalize else optimum)
    atomic_write_bytes(files["convergence_png"], png)
    return {"out": out, "scenario": sc.name, "methods": {r["method"]: r for r in rows},
            "missing": missing, "files": files, "statistics": stats, "sa_warnings": warnings}


def _record_results(out: str, stats: Mapping[str, Any],
                    found: Mapping[str, Sequence[Mapping[str, Any]]],
                    warnings: Sequence[str], extra: Mapping[str, Any]) -> None:
    """Keep the statistics and the trials' round counts in experiment.json (keys
    ``statistics``, ``trial_rounds``, ``sa_warnings``, and ``extra``'s: the claims and their
    verdicts; rewritten only when they change)."""
    path = os.path.join(out, EXPERIMENT)
    with open(path, encoding="utf-8") as f:
        data = json.load(f)
    rounds = {m: [{k: b.get(k) for k in ("trial", "mcdags_rounds", "sa_rounds",
                                         "round_phases", "phase_evaluations")}
                  for b in bests] for m, bests in found.items()}
    new = {**data, "statistics": stats, "trial_rounds": rounds, "sa_warnings": list(warnings),
           **extra}
    if json.loads(json.dumps(new)) != data:
        atomic_write_json(path, new)
