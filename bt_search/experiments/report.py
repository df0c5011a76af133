"""The report of a comparison experiment, written from its folder alone (``plot_only``
needs nothing else): ``results.csv`` and ``results.md`` (one row per method), ``trials.csv``
(one row per trial) and ``convergence.png``.

A trial's *final reward* is its answer's f(b) on the trial's training seeds (the answer of
:func:`~bt_search.search.summary.summarise_run`: the tree chosen on validation worlds when
the scenario sets ``learning.validation_episodes``, else the search's best). *Normalized* is
the answer's held-out mean over the manual design's on the same worlds. The curves are the
best training reward so far, divided by the manual design's f(b) on each trial's training
seeds when the task has one. For a task with a known optimal tree (multiplication: 1.0)
the tables count the trials whose answer reaches it.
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
from bt_search.io.files import atomic_write_bytes, atomic_write_text, read_jsonl
from bt_search.io.plots import DISPLAY_NAMES, convergence_comparison_png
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
               "optimum", "reached_optimum")
_TRIAL_FIELDS = ("method", "trial", "seed", "reward", "evaluations", "stopped", "heldout_mean",
                 "manual_reward", "normalized_reward", "normalized", "reached_optimum",
                 "search_best_reward", "validation_reward", "seconds", "tree")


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
        "method": method, "name": DISPLAY_NAMES.get(method, method), "trials": len(bests),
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
    return row


def _csv(rows: Sequence[Mapping[str, Any]], fields: Sequence[str]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(fields), extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for row in rows:
        w.writerow({k: "" if row.get(k) is None else row[k] for k in fields})
    return buf.getvalue()


def _pm(mean: float | None, sem: float | None) -> str:
    if mean is None:
        return "–"
    return f"{mean:.4g} ± {sem or 0.0:.2g}"


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def _num(v: float | None) -> str:
    return "–" if v is None else f"{v:.4g}"


def _markdown(sc: Scenario, spec: Mapping[str, Any], rows: Sequence[Mapping[str, Any]],
              has_manual: bool, optimum: float | None, missing: Sequence[str]) -> str:
    budget = spec.get("max_evaluations")
    lines = [f"# Experiment: {sc.name}", ""]
    what = (f"Scenario `{spec['source']}` (task `{sc.task_id}`); trial *k* learns with seed "
            f"{sc.seed} + *k*; budget: "
            + (f"{budget} distinct evaluations per trial" if budget else
               f"{sc.learning.rounds} rounds of {sc.learning.samples_per_round} samples")
            + f", f(b) over {_plural(sc.learning.episodes_per_evaluation, 'training episode')}.")
    lines += [what, ""]
    chosen = ("the tree chosen among the search's best on "
              f"{sc.learning.validation_episodes} validation worlds"
              if sc.learning.validation_episodes else "the search's best tree")
    notes = [f"*Final reward*: the f(b) of each trial's answer ({chosen}) on its training "
             "seeds."]
    if has_manual:
        notes.append(f"*Normalized*: the answer's held-out mean reward divided by the "
                     f"manual design's, both on {spec['heldout_episodes']} episodes from "
                     f"seed {spec['heldout_seed']}"
                     + (f" (manual design: {spec['manual_heldout']['mean']:.4g} ± "
                        f"{spec['manual_heldout']['sem']:.2g})"
                        if isinstance(spec.get("manual_heldout"), dict) else "") + ".")
    if optimum is not None:
        notes.append(f"*Reached optimum*: trials whose final reward is the optimum, "
                     f"{optimum:#.3g}.")
    lines += [" ".join(notes), ""]
    head = ["Method", "Trials", "Final reward (mean ± s.e.)", "Median", "Best"]
    if has_manual:
        head += ["Normalized (mean ± s.e.)", "Normalized median", "Normalized best"]
    if optimum is not None:
        head.append("Reached optimum")
    lines += ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for r in rows:
        cells = [f"{r['name']} (`{r['method']}`)", str(r["trials"]),
                 _pm(r["reward_mean"], r["reward_sem"]), _num(r["reward_median"]),
                 _num(r["reward_best"])]
        if has_manual:
            cells += [_pm(r["normalized_mean"], r["normalized_sem"]),
                      _num(r["normalized_median"]), _num(r["normalized_best"])]
        if optimum is not None:
            cells.append(f"{r['reached_optimum']} / {r['trials']}")
        lines.append("| " + " | ".join(cells) + " |")
    if missing:
        lines += ["", f"Not finished ({len(missing)}): " + ", ".join(missing) + "."]
    return "\n".join(lines) + "\n"


def _curve(folder: str, scale: float) -> tuple[np.ndarray, np.ndarray]:
    records, _ = read_jsonl(os.path.join(folder, PROGRESS))
    xs = np.asarray([int(r["evaluation"]) for r in records], dtype=float)
    ys = np.asarray([float(r["best_reward"]) for r in records], dtype=float) / scale
    return xs, ys


def write_summary(out: str, spec: Mapping[str, Any], methods: Sequence[str],
                  trials: int) -> dict[str, Any]:
    """Write results.csv, results.md, trials.csv and convergence.png from the trial folders."""
    sc = scenario_from_mapping(spec["scenario"], spec["source"])
    has_manual = sc.task.manual_tree is not None
    optimum = _optimum(sc, spec)
    found, missing = _load_trials(out, methods, trials)
    if missing:
        log.warning("%d trials not finished: %s", len(missing), ", ".join(missing))
    rows = [_method_row(m, found[m], optimum) for m in methods]
    trial_rows = []
    for m in methods:
        for b in found[m]:
            row = dict(b)
            row["reached_optimum"] = _reached(b, optimum)
            trial_rows.append(row)
    files = {"results_csv": os.path.join(out, RESULTS_CSV),
             "results_md": os.path.join(out, RESULTS_MD),
             "trials_csv": os.path.join(out, TRIALS_CSV),
             "convergence_png": os.path.join(out, CONVERGENCE)}
    atomic_write_text(files["results_csv"], _csv(rows, _ROW_FIELDS))
    atomic_write_text(files["trials_csv"], _csv(trial_rows, _TRIAL_FIELDS))
    atomic_write_text(files["results_md"], _markdown(sc, spec, rows, has_manual, optimum,
                                                     missing))
    normalize = has_manual and all(b.get("manual_reward") for bs in found.values() for b in bs)
    if has_manual and not normalize:
        log.warning("a trial has no manual-design reward: the curves are not normalized")
    curves = {m: [_curve(b["folder"], float(b["manual_reward"]) if normalize else 1.0)
                  for b in found[m]] for m in methods}
    n = max((len(v) for v in found.values()), default=0)
    ylabel = ("best reward so far ÷ manual design's reward\n(training seeds; 1.0 = manual design)"
              if normalize else "best reward so far, f(b)\n(mean episode return, training seeds)")
    png = convergence_comparison_png(
        curves, title=f"{sc.name}: mean ± standard error over {n} trial{'s' if n != 1 else ''}",
        ylabel=ylabel, manual=normalize, optimum=None if normalize else optimum)
    atomic_write_bytes(files["convergence_png"], png)
    return {"out": out, "scenario": sc.name, "methods": {r["method"]: r for r in rows},
            "missing": missing, "files": files}
