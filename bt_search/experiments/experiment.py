"""The paper's comparison experiment (Sec. V, Fig. 4/5): several methods, several trials each.

Trial ``k`` of every method learns with the scenario's seed plus ``k`` (so the methods meet
the same training worlds trial by trial). Trials run in parallel worker processes, each a
serial :class:`~bt_search.search.learner.Learner`, so a trial's result depends on its seed only.

The output folder::

    out/experiment.json               what was asked (scenario, budget, held-out episodes,
                                      methods, trials, variants), and the report's
                                      ``statistics``, ``trial_rounds``, ``sa_warnings``
    out/<method>/trial-<k>/           a learn run folder (``bt-search learn --resume`` works
        run.json progress.jsonl           on it): the append-only progress log,
        checkpoint.json best.json         the best tree and its rewards, and the
        curve.csv                         best-so-far curve (written by the report)
    out/<method>@paper/trial-<k>/     the same with the ``paper`` settings variant
    out/results.csv  out/results.md   one row per method: final reward mean ± s.e., ...,
                                      bootstrap interval, Holm-corrected p, rounds
    out/trials.csv                    one row per trial
    out/convergence.png               best reward so far against distinct evaluations
    out/trials.png                    the per-trial held-out results, a column per method

The folder is the experiment's whole state, with relative paths only (a shipped scenario is
recorded by name): a partial folder copied or cloned elsewhere resumes there to the files an
uninterrupted run writes (timings aside).

Resuming: a trial whose ``best.json`` exists is skipped; a trial with only a partial
``progress.jsonl`` is resumed by replaying its log (cached results, identical search). A
folder kept small, every finished trial's ``progress.jsonl`` dropped (its ``curve.csv``
kept), still re-plots and resumes: the unfinished trials run from their start.
``plot_only`` rebuilds the tables and the plot from the files without running anything.

Each trial's answer is what ``learn`` would answer for the same scenario and seed
(:func:`~bt_search.search.summary.summarise_run`: the tree chosen on validation worlds when
the scenario sets ``learning.validation_episodes``, else the search's best); that tree is
then evaluated on the scenario's ``evaluation`` worlds, and so is the manual design, once
per experiment. The tables and the plot are :mod:`bt_search.experiments.report`'s.
"""

from __future__ import annotations

import contextlib
import json
import logging
import os
import signal
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import Executor, Future, as_completed
from types import FrameType
from typing import Any

from bt_search.checks import did_you_mean
from bt_search.errors import BtSearchError, UserInputError
from bt_search.evaluation.evaluator import held_out
from bt_search.evaluation.executors import PebbleExecutor, default_workers
from bt_search.experiments.claims import read_claims
from bt_search.experiments.report import (
    EXPERIMENT,
    reference_of,
    references,
    trial_folder,
    write_summary,
)
from bt_search.experiments.same_runs import folder_difference
from bt_search.experiments.trial import TrialJob, run_experiment_trial
from bt_search.io.files import atomic_write_json, read_versioned_json
from bt_search.io.plots import row_key, split_row_key
from bt_search.io.progress import RunProgress
from bt_search.io.run_folder import BEST, FORMAT_VERSION
from bt_search.io.scenario_files import load_scenario_arg, scenario_label
from bt_search.io.trial_watch import TrialsSnapshot, TrialWatch, WatchedTrial
from bt_search.scenario.loader import Scenario, scenario_from_mapping, with_learning_settings
from bt_search.search.methods import METHODS, PAPER_METHODS
from bt_search.search.settings import VARIANTS

__all__ = ["TrialJob", "check_methods", "check_variants", "run_experiment",
           "run_experiment_trial"]

log = logging.getLogger(__name__)


# --- validation -----------------------------------------------------------------------------
DEFAULT_TRIALS = 3
"""Trials per method when none are asked for (and the folder holds none)."""


def check_variants(variants: Sequence[str] | str | None) -> list[str]:
    """``variants`` (a sequence or one comma-separated string; None: ``ours``) as a list of
    known, distinct variant names in :data:`VARIANTS` order; else a one-line
    :class:`~bt_search.errors.UserInputError`."""
    if variants is None:
        return ["ours"]
    if isinstance(variants, str):
        variants = [v.strip() for v in variants.split(",") if v.strip()]
    if not variants:
        raise UserInputError(f"variants: expected one or more of {', '.join(VARIANTS)}")
    for v in variants:
        if v not in VARIANTS:
            raise UserInputError(f"variants: unknown variant {v!r}"
                                 f"{did_you_mean(str(v), VARIANTS)}; the variants are: "
                                 f"{', '.join(VARIANTS)}")
    if len(set(variants)) != len(variants):
        raise UserInputError("variants: a variant is given twice")
    return [v for v in VARIANTS if v in variants]


def check_methods(methods: Sequence[str] | str) -> list[str]:
    """``methods`` (a sequence or one comma-separated string) as a list of known, distinct
    method names; else a one-line :class:`~bt_search.errors.UserInputError`."""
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
def run_experiment(scenario_path: str, methods: Sequence[str] | str | None,
                   trials: int | None, out: str, *,
                   max_evaluations: int | None = None, workers: int | None = None,
                   plot_only: bool = False, heldout_episodes: int | None = None,
                   progress: Callable[[TrialsSnapshot], None] | None = None,
                   catch_signals: bool = False,
                   variants: Sequence[str] | str | None = None,
                   settings: Sequence[str] = (), claims: str | None = None) -> dict[str, Any]:
    """Run ``trials`` trials of each of ``methods`` on the scenario (a file or a shipped
    name) into ``out`` (see the module docstring), then write the tables and the
    convergence plot of every row and trial the folder holds (with ``plot_only``, of
    ``methods`` and ``trials`` when given). Returns a summary: ``out``, ``scenario``,
    ``ran``/``skipped`` (trials finished now / before), ``missing`` (trials without a
    ``best.json``), ``methods`` (the per-method rows of ``results.csv``), ``files`` and
    ``interrupted`` (the signal that stopped it, or 0).

    ``variants`` (default ``ours``: the scenario as given) runs every method in each
    settings variant of :data:`~bt_search.search.settings.VARIANTS`: ``paper`` turns the
    scenario's settings beyond the paper off; its rows are ``METHOD@paper``, its trials in
    ``out/METHOD@paper/``, each trial meeting the same seed as the method's.

    ``settings`` (``--set KEY=VALUE``) change the scenario's ``learning`` block for every
    trial (``method`` and ``max_evaluations`` excepted: the experiment sets them), e.g.
    ``initial_mcdags_rounds=2`` so that SA rounds run inside a small budget; they are part
    of the scenario the folder records, so resuming needs the same ones.

    ``claims``: a claims file (:mod:`bt_search.experiments.claims`), checked against this
    command's methods before anything runs and kept in ``experiment.json``; every later
    report judges those claims (a new file replaces them).

    ``methods`` may also be one comma-separated string; None: the paper's methods, and
    ``trials`` None: 3 (with ``plot_only``, both and ``variants`` default to the folder's).
    ``workers`` defaults to the CPU count; ``heldout_episodes`` to the scenario's
    ``evaluation.episodes``. ``progress`` receives a
    :class:`~bt_search.io.trial_watch.TrialsSnapshot` twice a second (from another thread).
    With ``catch_signals`` (main thread only), the first SIGINT/SIGTERM stops the trials in
    flight at once and writes the tables of the finished ones: running the same experiment
    again skips those and resumes the others from their logs; a second signal ends the
    process at once.
    """
    spec_path = os.path.join(out, EXPERIMENT)
    spec: dict[str, Any] = {}
    if plot_only:
        if settings:
            raise UserInputError("--set: not with --plot-only (the folder's scenario, settings "
                                 "included, is what it tabulates)")
        spec = _read_spec(spec_path, out)
    methods = check_methods(spec.get("methods", PAPER_METHODS) if methods is None else methods)
    variants = check_variants(spec.get("variants") if variants is None else variants)
    trials = int(spec.get("trials", DEFAULT_TRIALS)) if trials is None else trials
    keys = [row_key(m, v) for m in methods for v in variants]
    _check_count(trials, "trials", optional=False)
    _check_count(max_evaluations, "max_evaluations")
    _check_count(workers, "workers")
    _check_count(heldout_episodes, "heldout_episodes")
    claimed = (None if claims is None
               else read_claims(claims, keys, references(keys, reference_of(keys))))
    if plot_only:
        ran, skipped, interrupted = 0, 0, 0
    else:
        sc = with_learning_settings(load_scenario_arg(scenario_path), settings,
                                    SET_BY_EXPERIMENT,
                                    "set by the experiment itself (--methods, "
                                    "--max-evaluations)")
        _check_variants_differ(sc, variants)
        spec = _spec(sc, max_evaluations, heldout_episodes)
        if claimed is not None:
            spec["claims"] = claimed
        spec = _merge_spec(spec_path, spec, methods, trials, out, variants)
        ran, skipped, interrupted = _run_trials(spec, keys, trials, out,
                                                workers or default_workers(), progress,
                                                catch_signals)
        # the tables are the folder's: every row and trial it holds, not only those asked
        keys = [row_key(m, v) for m in spec["methods"] for v in spec["variants"]]
        trials = int(spec["trials"])
    if plot_only and claimed is not None:
        spec["claims"] = claimed
    summary = write_summary(out, spec, keys, trials)
    summary.update({"ran": ran, "skipped": skipped, "interrupted": interrupted})
    return summary


def _check_variants_differ(sc: Scenario, variants: Sequence[str]) -> None:
    """Warn about a variant whose settings are the scenario's own (its rows repeat ours)."""
    for v in variants:
        if v != "ours" and sc.learning.replace(**VARIANTS[v][1]) == sc.learning:
            log.warning("variant %s: %s sets none of %s, so its rows are the same runs as "
                        "the scenario's own", v, sc.source, ", ".join(VARIANTS[v][1]))


def _spec(sc: Scenario, max_evaluations: int | None,
          heldout_episodes: int | None) -> dict[str, Any]:
    return {
        "version": FORMAT_VERSION,
        "scenario": dict(sc.raw),
        "source": scenario_label(sc.source),
        # the budget the trials get: the experiment's, else the scenario's own
        "max_evaluations": (sc.learning.max_evaluations if max_evaluations is None
                            else max_evaluations),
        "heldout_episodes": heldout_episodes or sc.evaluation.episodes,
        "heldout_seed": sc.evaluation.seed,
    }


def _read_spec(path: str, out: str) -> dict[str, Any]:
    if not os.path.exists(path):
        raise UserInputError(f"{out}: no experiment here (no {EXPERIMENT}); run it first")
    return read_versioned_json(path, FORMAT_VERSION, "an experiment file")


_SAME = ("scenario", "max_evaluations", "heldout_episodes", "heldout_seed")
SET_BY_EXPERIMENT = ("method", "max_evaluations")
"""Learning keys every trial gets from the experiment (``--methods``, ``--max-evaluations``)."""


def _merge_spec(path: str, spec: dict[str, Any], methods: list[str], trials: int,
                out: str, variants: Sequence[str] = ("ours",)) -> dict[str, Any]:
    """Write experiment.json; an existing one must describe the same experiment (more
    methods or trials may be added)."""
    if os.path.exists(path):
        old = _read_spec(path, out)
        differ = folder_difference(old, spec, _SAME, SET_BY_EXPERIMENT, EXPERIMENT)
        if differ is not None:
            raise UserInputError(
                f"{out}: holds an experiment with a different {differ}; choose another "
                "output folder, or re-plot it with plot_only")
        spec = {**old, **spec}
        spec["methods"] = list(dict.fromkeys([*old.get("methods", []), *methods]))
        spec["trials"] = max(int(old.get("trials", 0)), trials)
        spec["variants"] = [v for v in VARIANTS
                            if v in {*old.get("variants", ["ours"]), *variants}]
    else:
        if os.path.exists(out) and not os.path.isdir(out):
            raise UserInputError(f"{out}: exists and is not a folder")
        if os.path.isdir(out) and os.listdir(out):
            raise UserInputError(f"{out}: folder exists, is not empty and is not an experiment")
        os.makedirs(out, exist_ok=True)
        spec = {**spec, "methods": methods, "trials": trials, "variants": list(variants)}
    atomic_write_json(path, spec)
    return spec


class Interrupted(BaseException):
    """SIGINT/SIGTERM during the trials (raised by the handler of :func:`_first_signal`)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


@contextlib.contextmanager
def _first_signal(active: bool) -> Iterator[None]:
    """Within the block, the first SIGINT/SIGTERM raises :class:`Interrupted`, and a second
    one ends the process as usual (KeyboardInterrupt, or death by SIGTERM)."""
    if not active:
        yield
        return

    def handler(signum: int, frame: FrameType | None) -> None:
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        raise Interrupted(signum)

    previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


def _watched(jobs: Sequence[TrialJob]) -> list[WatchedTrial]:
    out = []
    for job in jobs:
        cfg = job.scenario().learning
        out.append(WatchedTrial(job.key, job.trial, job.folder, RunProgress(
            cfg.rounds, cfg.samples_per_round, cfg.max_evaluations, cfg.max_seconds)))
    return out


def _run_trials(spec: dict[str, Any], keys: list[str], trials: int, out: str,
                workers: int, progress: Callable[[TrialsSnapshot], None] | None = None,
                catch_signals: bool = False) -> tuple[int, int, int]:
    """Run the trials still missing; returns how many ran, were skipped, and the signal
    that stopped them (0 if none: then all ran)."""
    pending: list[tuple[str, int]] = []
    skipped = 0
    for k in range(trials):  # trial 0 of every method first: partial results stay balanced
        for m in keys:
            if os.path.exists(os.path.join(trial_folder(out, m, k), BEST)):
                skipped += 1
            else:
                pending.append((m, k))
    if skipped:
        log.info("%d trials already finished; skipped", skipped)
    if not pending:
        return 0, skipped, 0
    sc = scenario_from_mapping(spec["scenario"], spec["source"])
    n = min(workers, len(pending))
    # workers ignore SIGINT; the first signal here stops them all at once (their logs are
    # on disk: those trials resume from them)
    pool: Executor | None = PebbleExecutor(n) if n > 1 else None
    interrupted = 0
    failures: list[tuple[TrialJob, str]] = []
    jobs: list[TrialJob] = []
    try:
        with _first_signal(catch_signals):
            manual = _manual_heldout(spec, sc, pool)
            atomic_write_json(os.path.join(out, EXPERIMENT), spec)
            jobs = [TrialJob(json.dumps(spec["scenario"], sort_keys=True), spec["source"],
                             split_row_key(m)[0], k, trial_folder(out, m, k),
                             spec["max_evaluations"], int(spec["heldout_episodes"]),
                             int(spec["heldout_seed"]), manual, split_row_key(m)[1])
                    for m, k in pending]
            for job in jobs:
                os.makedirs(job.folder, exist_ok=True)
            watch = None if progress is None else TrialWatch(_watched(jobs), skipped,
                                                             progress)
            with watch or contextlib.nullcontext():
                failures = _execute(jobs, pool)
    except Interrupted as e:
        interrupted = e.signum
    finally:
        if pool is not None:  # stops the workers, with any trial still running
            pool.shutdown(wait=False, cancel_futures=True)
    if interrupted:
        ran = sum(os.path.exists(os.path.join(j.folder, BEST)) for j in jobs)
        return ran, skipped, interrupted
    if failures:
        first = failures[0]
        raise BtSearchError(f"{len(failures)} of {len(pending)} trials failed; first: "
                            f"{first[0].key} trial {first[0].trial}: {first[1]}")
    return len(pending), skipped, 0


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
                 job.key, job.trial, best["seed"], best["reward"], best["evaluations"],
                 best["seconds"])

    if pool is None:
        for job in jobs:
            done(job, run_experiment_trial(job))
        return failures
    futures: dict[Future[dict[str, Any]], TrialJob] = {pool.submit(run_experiment_trial, j): j
                                                       for j in jobs}
    for fut in as_completed(futures):
        job = futures[fut]
        try:
            done(job, fut.result())
        except UserInputError:
            raise
        except Exception as e:  # a crashed trial: the others go on; reported at the end
            log.error("%s trial %d failed: %s: %s", job.key, job.trial,
                      type(e).__name__, e)
            failures.append((job, f"{type(e).__name__}: {e}"))
    return failures
