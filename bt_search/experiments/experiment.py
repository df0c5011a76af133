"""The paper's comparison experiment (Sec. V, Fig. 4/5): several methods, several trials each.

Trial ``k`` of every method learns with the scenario's seed plus ``k`` (so the methods meet
the same training worlds trial by trial). Trials run in parallel worker processes, each a
serial :class:`~bt_search.learner.Learner`, so a trial's result depends on its seed only.

The output folder::

    out/experiment.json               what was asked (scenario, budget, held-out episodes)
    out/<method>/trial-<k>/           a learn run folder (``bt-search learn --resume`` works
        run.json progress.jsonl           on it): the append-only progress log,
        checkpoint.json best.json         the best tree and its rewards
    out/results.csv  out/results.md   one row per method: final reward mean ± s.e., ...
    out/trials.csv                    one row per trial
    out/convergence.png               best reward so far against distinct evaluations

Resuming: a trial whose ``best.json`` exists is skipped; a trial with only a partial
``progress.jsonl`` is resumed by replaying its log (cached results, identical search).
``plot_only`` rebuilds the tables and the plot from the files without running anything.

Rewards: *final reward* is the best tree's f(b) on its trial's training seeds (what the
learner maximised). For a task with a manual design, *normalized* is the best tree's held-out
mean reward over the manual design's, both on the scenario's ``evaluation`` worlds, and the
convergence curves are divided by the manual design's f(b) on each trial's training seeds
(the same seeds the log's rewards come from). For a task with a known optimal tree
(multiplication: 1.0) the tables count the trials that reached it.
"""

from __future__ import annotations

import csv
import io
import json
import logging
import math
import os
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any

import numpy as np

from bt_search.checks import did_you_mean
from bt_search.errors import BtSearchError, UserInputError
from bt_search.evaluation.evaluator import held_out
from bt_search.evaluation.executors import default_workers
from bt_search.io.files import (
    atomic_write_bytes,
    atomic_write_json,
    atomic_write_text,
    read_jsonl,
    read_versioned_json,
)
from bt_search.io.plots import DISPLAY_NAMES, convergence_comparison_png
from bt_search.io.run_folder import BEST, FORMAT_VERSION, PROGRESS, RUN, ResumeMismatch, RunFolder
from bt_search.scenario.loader import Scenario, load_scenario, scenario_from_mapping
from bt_search.search.learner import Learner
from bt_search.search.methods import METHODS

__all__ = ["DISPLAY_NAMES", "run_experiment", "run_trial"]

log = logging.getLogger(__name__)

EXPERIMENT = "experiment.json"
RESULTS_CSV = "results.csv"
RESULTS_MD = "results.md"
TRIALS_CSV = "trials.csv"
CONVERGENCE = "convergence.png"
_OPT_TOL = 1e-9



# --- one trial (runs in a worker process) ----------------------------------------------------
@dataclass(frozen=True)
class TrialJob:
    """Everything a worker needs, as plain data (the scenario travels as JSON text)."""

    scenario_json: str
    source: str
    method: str
    trial: int
    folder: str
    max_evaluations: int | None
    heldout_episodes: int
    heldout_seed: int
    manual_heldout: Mapping[str, float] | None

    def scenario(self) -> Scenario:
        base = scenario_from_mapping(json.loads(self.scenario_json), self.source)
        sc = base.with_seed(base.seed + self.trial)
        return sc.with_learning(sc.learning.replace(method=self.method,
                                                    max_evaluations=self.max_evaluations))


def _can_resume(folder: str, run: Mapping[str, Any]) -> bool:
    try:
        with open(os.path.join(folder, RUN), encoding="utf-8") as f:
            old = json.load(f)
    except (OSError, ValueError):
        return False
    return (isinstance(old, dict) and old.get("version") == FORMAT_VERSION
            and old.get("scenario") == run["scenario"]
            and os.path.exists(os.path.join(folder, PROGRESS)))


def run_trial(job: TrialJob) -> dict[str, Any]:
    """Run (or resume) one trial in ``job.folder`` and write its ``best.json``; return it."""
    sc = job.scenario()
    run = {"version": FORMAT_VERSION, "scenario": dict(sc.raw), "source": sc.source,
           "runtime": "fast", "experiment": {"method": job.method, "trial": job.trial}}
    started = time.monotonic()
    resume = _can_resume(job.folder, run)
    while True:
        folder = RunFolder(job.folder, run)
        preload = folder.resume() if resume else []
        if not resume:
            folder.start()
        learner = Learner(sc, preload=preload, on_evaluation=folder.on_evaluation,
                          on_round=folder.on_round)
        try:
            result = learner.run()
        except ResumeMismatch:
            if not resume:
                raise
            log.warning("%s: the log does not replay (code changed?); rerunning from scratch",
                        job.folder)
            resume = False
            continue
        finally:
            folder.close()
        break
    best: dict[str, Any] = {
        "tree": result.best_tree, "reward": result.best_reward, "method": job.method,
        "trial": job.trial, "seed": sc.seed, "scenario": sc.name,
        "evaluations": result.evaluations, "rounds": result.rounds, "stopped": result.stopped,
        "training_seeds": list(learner.seeds), "resumed": bool(preload),
        "seconds": round(time.monotonic() - started, 3),
    }
    ev = learner.evaluator.cache.get(result.best_tree) if result.best_tree else None
    best["reconstructed"] = ev.reconstructed if ev else None
    best["heldout_episodes"] = job.heldout_episodes
    best["heldout_seed"] = job.heldout_seed
    best["heldout_mean"] = best["heldout_sem"] = None
    if result.best_tree:
        ho = held_out(sc.task_id, sc.task_params, result.best_tree, job.heldout_episodes,
                      job.heldout_seed)
        best["heldout_mean"], best["heldout_sem"] = ho["mean"], ho["sem"]
    manual = sc.task.manual_tree
    for key in ("manual_tree", "manual_reward", "normalized_reward", "manual_heldout_mean",
                "manual_heldout_sem", "normalized"):
        best[key] = None
    if manual is not None:
        ref = learner.evaluator.evaluate(str(manual))  # the learner's own training seeds
        best["manual_tree"] = str(manual)
        best["manual_reward"] = ref.reward
        if ref.reward:
            best["normalized_reward"] = result.best_reward / ref.reward
        if job.manual_heldout is not None:
            best["manual_heldout_mean"] = job.manual_heldout["mean"]
            best["manual_heldout_sem"] = job.manual_heldout["sem"]
            if job.manual_heldout["mean"] and best["heldout_mean"] is not None:
                best["normalized"] = best["heldout_mean"] / job.manual_heldout["mean"]
    folder.checkpoint({"round": result.rounds, "best_reward": result.best_reward},
                      done=result.stopped != "interrupted")
    folder.write_best(best)
    return best


# --- validation -----------------------------------------------------------------------------
def check_methods(methods: Sequence[str] | str) -> list[str]:
    if isinstance(methods, str):
        methods = [m.strip() for m in methods.split(",") if m.strip()]
    if not isinstance(methods, Sequence) or not methods:
        raise UserInputError(f"methods: expected one or more of {', '.join(METHODS)}")
    out: list[str] = []
    for m in methods:
        if not isinstance(m, str) or m not in METHODS:
            hint = did_you_mean(m, METHODS) if isinstance(m, str) else ""
            raise UserInputError(f"methods: unknown method {m!r}{hint}; the methods are: "
                                 f"{', '.join(METHODS)}")
        if m in out:
            raise UserInputError(f"methods: {m!r} is given twice")
        out.append(m)
    return out


def _check_count(value: object, name: str, optional: bool = True) -> int | None:
    if value is None and optional:
        return None
    if not isinstance(value, int) or isinstance(value, bool) or value < 1:
        raise UserInputError(f"{name}: expected a positive integer, got {value!r}")
    return value


# --- the experiment -------------------------------------------------------------------------
def run_experiment(scenario_path: str, methods: Sequence[str], trials: int, out: str, *,
                   max_evaluations: int | None = None, workers: int | None = None,
                   plot_only: bool = False, heldout_episodes: int | None = None
                   ) -> dict[str, Any]:
    """Run ``trials`` trials of each of ``methods`` on the scenario into ``out`` (see the
    module docstring), then write the tables and the convergence plot. Returns a summary:
    ``out``, ``scenario``, ``ran``/``skipped`` (trial counts), ``missing`` (trials without a
    ``best.json``), ``methods`` (the per-method rows of ``results.csv``) and ``files``.

    ``methods`` may also be one comma-separated string. ``workers`` defaults to the CPU
    count; ``heldout_episodes`` to the scenario's ``evaluation.episodes``.
    """
    methods = check_methods(methods)
    _check_count(trials, "trials", optional=False)
    _check_count(max_evaluations, "max_evaluations")
    _check_count(workers, "workers")
    _check_count(heldout_episodes, "heldout_episodes")
    spec_path = os.path.join(out, EXPERIMENT)
    if plot_only:
        spec = _read_spec(spec_path, out)
        ran, skipped = 0, 0
    else:
        sc = load_scenario(scenario_path)
        spec = _spec(sc, max_evaluations, heldout_episodes)
        spec = _merge_spec(spec_path, spec, methods, trials, out)
        ran, skipped = _run_trials(spec, methods, trials, out, workers or default_workers())
    summary = write_summary(out, spec, methods, trials)
    summary.update({"ran": ran, "skipped": skipped})
    return summary


def _spec(sc: Scenario, max_evaluations: int | None,
          heldout_episodes: int | None) -> dict[str, Any]:
    return {
        "version": FORMAT_VERSION,
        "scenario": dict(sc.raw),
        "source": sc.source,
        "max_evaluations": max_evaluations,
        "heldout_episodes": heldout_episodes or sc.evaluation.episodes,
        "heldout_seed": sc.evaluation.seed,
    }


def _read_spec(path: str, out: str) -> dict[str, Any]:
    if not os.path.exists(path):
        raise UserInputError(f"{out}: no experiment here (no {EXPERIMENT}); run it first")
    return read_versioned_json(path, FORMAT_VERSION, "an experiment file")


_SAME = ("scenario", "max_evaluations", "heldout_episodes", "heldout_seed")


def _merge_spec(path: str, spec: dict[str, Any], methods: list[str], trials: int,
                out: str) -> dict[str, Any]:
    """Write experiment.json; an existing one must describe the same experiment (more
    methods or trials may be added)."""
    if os.path.exists(path):
        old = _read_spec(path, out)
        for key in _SAME:
            if old.get(key) != spec[key]:
                raise UserInputError(
                    f"{out}: holds an experiment with a different {key.replace('_', ' ')} "
                    f"({old.get(key)!r} there, {spec[key]!r} now); choose another output "
                    "folder, or re-plot it with plot_only")
        spec = {**old, **spec}
        spec["methods"] = list(dict.fromkeys([*old.get("methods", []), *methods]))
        spec["trials"] = max(int(old.get("trials", 0)), trials)
    else:
        if os.path.exists(out) and not os.path.isdir(out):
            raise UserInputError(f"{out}: exists and is not a folder")
        if os.path.isdir(out) and os.listdir(out):
            raise UserInputError(f"{out}: folder exists, is not empty and is not an experiment")
        os.makedirs(out, exist_ok=True)
        spec = {**spec, "methods": methods, "trials": trials}
    atomic_write_json(path, spec)
    return spec


def _trial_folder(out: str, method: str, trial: int) -> str:
    return os.path.join(out, method, f"trial-{trial}")


def _run_trials(spec: dict[str, Any], methods: list[str], trials: int, out: str,
                workers: int) -> tuple[int, int]:
    pending: list[tuple[str, int]] = []
    skipped = 0
    for k in range(trials):  # trial 0 of every method first: partial results stay balanced
        for m in methods:
            if os.path.exists(os.path.join(_trial_folder(out, m, k), BEST)):
                skipped += 1
            else:
                pending.append((m, k))
    if skipped:
        log.info("%d trials already finished; skipped", skipped)
    if not pending:
        return 0, skipped
    sc = scenario_from_mapping(spec["scenario"], spec["source"])
    n = min(workers, len(pending))
    pool: Executor | None = ProcessPoolExecutor(max_workers=n) if n > 1 else None
    try:
        manual = _manual_heldout(spec, sc, pool)
        atomic_write_json(os.path.join(out, EXPERIMENT), spec)
        jobs = [TrialJob(json.dumps(spec["scenario"], sort_keys=True), spec["source"], m, k,
                         _trial_folder(out, m, k), spec["max_evaluations"],
                         int(spec["heldout_episodes"]), int(spec["heldout_seed"]), manual)
                for m, k in pending]
        for job in jobs:
            os.makedirs(job.folder, exist_ok=True)
        failures = _execute(jobs, pool)
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
    if failures:
        first = failures[0]
        raise BtSearchError(f"{len(failures)} of {len(pending)} trials failed; first: "
                            f"{first[0].method} trial {first[0].trial}: {first[1]}")
    return len(pending), skipped


def _manual_heldout(spec: dict[str, Any], sc: Scenario,
                    pool: Executor | None) -> dict[str, float] | None:
    """The manual design's held-out reward (computed once per experiment, kept in the spec)."""
    manual = sc.task.manual_tree
    if manual is None:
        return None
    cached = spec.get("manual_heldout")
    if isinstance(cached, dict) and cached.get("tree") == str(manual):
        return {"mean": float(cached["mean"]), "sem": float(cached["sem"])}
    ho = held_out(sc.task_id, sc.task_params, str(manual), int(spec["heldout_episodes"]),
                  int(spec["heldout_seed"]), executor=pool)
    spec["manual_heldout"] = {"tree": str(manual), "mean": ho["mean"], "sem": ho["sem"]}
    return {"mean": ho["mean"], "sem": ho["sem"]}


def _execute(jobs: list[TrialJob], pool: Executor | None) -> list[tuple[TrialJob, str]]:
    failures: list[tuple[TrialJob, str]] = []

    def done(job: TrialJob, best: Mapping[str, Any]) -> None:
        log.info("%s trial %d (seed %s): reward %.4g after %d evaluations, %.1f s",
                 job.method, job.trial, best["seed"], best["reward"], best["evaluations"],
                 best["seconds"])

    if pool is None:
        for job in jobs:
            done(job, run_trial(job))
        return failures
    futures: dict[Future[dict[str, Any]], TrialJob] = {pool.submit(run_trial, j): j
                                                       for j in jobs}
    for fut in as_completed(futures):
        job = futures[fut]
        try:
            done(job, fut.result())
        except UserInputError:
            raise
        except Exception as e:  # a crashed trial: the others go on; reported at the end
            log.error("%s trial %d failed: %s: %s", job.method, job.trial,
                      type(e).__name__, e)
            failures.append((job, f"{type(e).__name__}: {e}"))
    return failures


# --- tables and the plot --------------------------------------------------------------------
_ROW_FIELDS = ("method", "name", "trials", "reward_mean", "reward_sem", "reward_median",
               "reward_best", "evaluations_mean", "heldout_mean", "heldout_sem",
               "normalized_mean", "normalized_sem", "normalized_median", "normalized_best",
               "optimum", "reached_optimum")
_TRIAL_FIELDS = ("method", "trial", "seed", "reward", "evaluations", "stopped", "heldout_mean",
                 "manual_reward", "normalized_reward", "normalized", "reached_optimum",
                 "seconds", "tree")


def _stats(values: Sequence[float | None]) -> dict[str, float | None]:
    arr = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if not len(arr):
        return {"mean": None, "sem": None, "median": None, "best": None}
    sem = float(arr.std(ddof=1) / math.sqrt(len(arr))) if len(arr) > 1 else 0.0
    return {"mean": float(arr.mean()), "sem": sem, "median": float(np.median(arr)),
            "best": float(arr.max())}


def _load_trials(out: str, methods: Sequence[str],
                 trials: int) -> tuple[dict[str, list[dict[str, Any]]], list[str]]:
    found: dict[str, list[dict[str, Any]]] = {m: [] for m in methods}
    missing: list[str] = []
    for m in methods:
        for k in range(trials):
            path = os.path.join(_trial_folder(out, m, k), BEST)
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
        row["reached_optimum"] = sum(b["reward"] >= optimum - _OPT_TOL for b in bests)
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
    notes = ["*Final reward*: the best tree's f(b) on its trial's training seeds."]
    if has_manual:
        notes.append(f"*Normalized*: the best tree's held-out mean reward divided by the "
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
            row["reached_optimum"] = (None if optimum is None
                                      else bool(b["reward"] >= optimum - _OPT_TOL))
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
