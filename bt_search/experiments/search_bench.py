"""Search-quality benchmark: how often, and how fast, each method reaches a target reward.

:func:`search_benchmark` runs one learner per (method, seed) under a budget of distinct
evaluations and summarises each method in one row; :func:`format_table` renders the rows
as a Markdown table. ``bt-search bench SCENARIO --search`` calls these (each
result's README under docs/results/, e.g. docs/results/gp/README.md, gives its commands).

How a trial runs:

- the scenario's ``learning`` block is kept, except ``method``, ``max_evaluations`` (the
  budget) and ``rounds``, which is raised so that the budget, not the round count, ends the
  trial;
- the scenario's seed is replaced by the trial's seed, so every trial is deterministic: the
  same seed gives the same evaluations to the target on one worker or many;
- with ``stop_at_target`` (the default) a trial stops at the first evaluation that reaches
  ``target`` (meant for a target that is the optimum, 1.0 on the multiplication task);
  without it (``--full-budget``) every trial spends the whole budget, so the final rewards
  of the methods are at equal budget;
- a trial's answer (``chosen_tree``, ``normalized_reward``) is what ``learn`` gives
  (:func:`~bt_search.search.summary.summarise_run`); the target is measured on the search's
  best training reward, which is what the benchmark compares;
- the answer is then evaluated on ``heldout_episodes`` of the scenario's ``evaluation``
  worlds (:func:`~bt_search.evaluation.evaluator.held_out`, as ``experiment`` does):
  ``heldout_reward``; the manual design is evaluated there once per benchmark;
- ``target`` may be :data:`MANUAL_HELDOUT` instead of a number: the manual design's held-out
  reward. Each time a trial's incumbent (its best training tree) changes, the incumbent is
  evaluated on the same held-out worlds; those episodes are not learning evaluations (they
  do not count against the budget, nor towards ``evaluations_to_target``, and the learner
  never sees them). The trial reaches the target at the first evaluation whose incumbent's
  held-out reward is at least the manual design's (normalized reward >= 1.0);
- ``settings`` (``--set KEY=VALUE``, :func:`with_settings`) change the scenario's
  ``learning`` block for every trial, checked as in the file, to compare a method with a
  setting changed (e.g. ``--set selection=authors``);
- trials run in separate processes (``concurrent.futures.ProcessPoolExecutor``) when
  ``workers > 1``; what travels to a worker is the scenario as JSON text;
- with ``out`` (``--out DIR``) every finished trial is written to ``DIR/trials/`` as it
  ends (:data:`BENCH_SPEC` records what the benchmark is), and a run given the same
  folder runs only the trials it lacks: an interrupted benchmark resumes, on this machine
  or another, with the same trials (each is deterministic in its seed; only ``seconds``
  is measured anew), and more ``--methods`` or ``--seeds`` extend it. A folder that holds
  a benchmark of another scenario, budget, target or held-out setting is refused.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import math
import os
import statistics
import time
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from typing import Any

from bt_search.errors import UserInputError
from bt_search.evaluation.evaluator import held_out, held_out_floor
from bt_search.evaluation.stats import ratio
from bt_search.experiments.round_stats import round_record, summarise_rounds
from bt_search.experiments.same_runs import folder_difference
from bt_search.io.files import atomic_write_json
from bt_search.scenario.loader import Scenario, scenario_from_mapping, with_learning_settings

log = logging.getLogger(__name__)

MAX_ROUNDS = 100_000
"""The round limit of a benchmark trial (the largest the configuration accepts)."""


MANUAL_HELDOUT = "manual-heldout"
"""The target that is the manual design's reward on the held-out worlds (module docstring)."""

Target = float | str
"""A reward, or :data:`MANUAL_HELDOUT`."""


def parse_target(text: str) -> Target:
    """``--target``: a number, or :data:`MANUAL_HELDOUT`; else a one-line
    :class:`~bt_search.errors.UserInputError`."""
    if text.strip() == MANUAL_HELDOUT:
        return MANUAL_HELDOUT
    try:
        value = float(text)
    except ValueError:
        raise UserInputError(f"--target {text}: expected a reward (a number) or "
                             f"{MANUAL_HELDOUT}") from None
    if not math.isfinite(value):
        raise UserInputError(f"--target {text}: expected a finite reward")
    return value


TRIAL_KEYS = ("method", "max_evaluations", "rounds")
"""The ``learning`` keys every trial sets itself (see the module docstring)."""


def with_settings(scenario: Scenario, assignments: Sequence[str]) -> Scenario:
    """``scenario`` with ``KEY=VALUE`` assignments applied to its ``learning`` block
    (:func:`~bt_search.scenario.loader.with_learning_settings`); :data:`TRIAL_KEYS` are
    refused, every trial sets them itself."""
    return with_learning_settings(scenario, assignments, TRIAL_KEYS,
                                  "set by every trial itself (--methods, --max-evaluations)")


@dataclass(frozen=True)
class Trial:
    """The outcome of one learner run. ``final_reward`` and ``best_tree``: the search's best
    training reward (what ``target`` is measured against) and its tree; ``chosen_tree`` and
    ``normalized_reward``: the run's answer as ``learn`` gives it (the tree chosen on
    validation worlds when the scenario sets ``validation_episodes``)."""

    method: str
    seed: int
    reached: bool
    evaluations_to_target: int | None
    final_reward: float
    evaluations: int
    seconds: float
    best_tree: str | None
    chosen_tree: str | None
    normalized_reward: float | None
    heldout_reward: float | None = None
    heldout_normalized: float | None = None
    heldout_checks: int = 0
    improvements: list[list[float]] = field(default_factory=list)
    """``[evaluation, best reward]`` at each new best training reward: the trial's curve,
    which any other target is read from afterwards (:func:`evaluations_to`)."""
    heldout_info: dict[str, float] = field(default_factory=dict)
    """The task's mean ``info`` figures of the answer on the held-out worlds (e.g. the
    share of them it ``completed``)."""
    rounds: list[dict[str, Any]] = field(default_factory=list)
    """What each round did (:func:`~bt_search.experiments.round_stats.round_record`)."""


def evaluations_to(trial: Trial, target: float) -> int | None:
    """The distinct evaluation at which ``trial``'s best training reward first reached
    ``target`` (None if it never did, or the trial kept no curve)."""
    return next((int(e) for e, f in trial.improvements if f >= target), None)


def heldout_mean(scenario: Scenario, tree: str, episodes: int) -> float:
    """``tree``'s mean reward on the first ``episodes`` of the scenario's evaluation worlds."""
    return float(held_out(scenario.task_id, scenario.task_params, tree, episodes,
                          scenario.evaluation.seed)["mean"])


def manual_heldout(scenario: Scenario, episodes: int) -> float | None:
    """The manual design's :func:`heldout_mean` (None if the task has none)."""
    manual = scenario.task.manual_tree
    return None if manual is None else heldout_mean(scenario, str(manual), episodes)


def check_target(target: Target, manual: float | None, heldout_episodes: int) -> None:
    """:data:`MANUAL_HELDOUT` needs a manual design and held-out episodes; else a one-line
    :class:`~bt_search.errors.UserInputError`."""
    if target == MANUAL_HELDOUT and (manual is None or heldout_episodes < 1):
        raise UserInputError(f"--target {MANUAL_HELDOUT}: needs the task's manual design "
                             "and at least one held-out episode")


def run_to_target(scenario_json: str, source: str, method: str, seed: int,
                  max_evaluations: int, target: Target, stop_at_target: bool,
                  heldout_episodes: int = 0, manual: float | None = None) -> Trial:
    """One learner run until ``target`` (when ``stop_at_target``) or the budget, then its
    answer, evaluated on ``heldout_episodes`` held-out worlds when positive (the worker
    entry point: plain arguments only). ``manual``: the manual design's held-out reward,
    which normalizes the answer's and is the target when ``target`` is
    :data:`MANUAL_HELDOUT`."""
    from bt_search.search.learner import Learner
    from bt_search.search.summary import summarise_run

    base = scenario_from_mapping(json.loads(scenario_json), source).with_seed(seed)
    rounds = max(base.learning.rounds, MAX_ROUNDS)
    on_heldout = target == MANUAL_HELDOUT
    # a reward target stops the learner itself (stop_reward); the held-out one from here
    stop_reward = float(target) if stop_at_target and not on_heldout else None
    scenario = base.with_learning(base.learning.replace(
        method=method, max_evaluations=max_evaluations, rounds=rounds,
        stop_reward=stop_reward))
    check_target(target, manual, heldout_episodes)
    first: list[int] = []
    checked: dict[str, float] = {}
    learner: Learner | None = None

    def reached(rec: dict[str, Any]) -> bool:
        if not on_heldout:
            return bool(rec["best_reward"] >= target)
        incumbent = learner.best_tree if learner is not None else None
        if incumbent is None:
            return False
        if incumbent not in checked:  # the incumbent changed: measure it held out
            checked[incumbent] = heldout_mean(scenario, incumbent, heldout_episodes)
        assert manual is not None
        return checked[incumbent] >= manual

    curve: list[list[float]] = []

    def on_evaluation(rec: dict[str, Any]) -> None:
        if not curve or rec["best_reward"] > curve[-1][1]:
            curve.append([int(rec["evaluation"]), float(rec["best_reward"])])
        if not first and reached(rec):
            first.append(int(rec["evaluation"]))
            if stop_at_target and on_heldout and learner is not None:
                learner.stop_requested = True

    round_log: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    learner = Learner(scenario, on_evaluation=on_evaluation,
                      on_round=lambda rec: round_log.append(round_record(rec)))
    result = learner.run()
    seconds = time.perf_counter() - t0
    answer = summarise_run(learner, result)
    heldout = None
    info: dict[str, float] = {}
    chosen = None if answer.tree is None else str(answer.tree)
    if heldout_episodes > 0 and chosen:
        ho = held_out(scenario.task_id, scenario.task_params, chosen, heldout_episodes,
                      scenario.evaluation.seed)
        heldout, info = float(ho["mean"]), dict(ho["info"])
    floor = 0.0 if heldout is None or manual is None else held_out_floor(
        scenario.task_id, scenario.task_params, heldout_episodes, scenario.evaluation.seed)
    log.info("%s seed %d: best %.4f after %d evaluations (%.1f s), held out %s", method,
             seed, result.best_reward, result.evaluations, seconds,
             "-" if heldout is None else f"{heldout:.4f}")
    return Trial(method, seed, bool(first), first[0] if first else None, result.best_reward,
                 result.evaluations, seconds, result.best_tree, chosen,
                 answer.normalized_reward, heldout, ratio(heldout, manual, floor), len(checked),
                 curve, info, round_log)


BENCH_SPEC = "bench-search.json"
"""What a benchmark folder's trials are (scenario, budget, target, held-out worlds)."""


def _trial_path(out: str, method: str, seed: int) -> str:
    return os.path.join(out, "trials", f"{method}-seed{seed}.json")


def open_folder(out: str, scenario: Scenario, max_evaluations: int, target: Target,
                stop_at_target: bool, heldout_episodes: int, manual: float | None) -> None:
    """Make ``out`` a benchmark folder of these settings, or check that it is one (a
    one-line :class:`~bt_search.errors.UserInputError` if it holds another benchmark)."""
    _open_folder(out, {"scenario": json.loads(scenario.to_json()),
                       "max_evaluations": max_evaluations, "target": target,
                       "stop_at_target": stop_at_target,
                       "heldout_episodes": heldout_episodes, "manual": manual})


def _open_folder(out: str, spec: dict[str, Any]) -> None:
    path = os.path.join(out, BENCH_SPEC)
    try:
        with open(path, encoding="utf-8") as f:
            old = json.load(f)
    except FileNotFoundError:
        os.makedirs(os.path.join(out, "trials"), exist_ok=True)
        atomic_write_json(path, spec)
        return
    except (OSError, ValueError) as e:
        raise UserInputError(f"{path}: unreadable: {e}") from None
    differ = folder_difference(old, spec, spec, TRIAL_KEYS, path)
    if differ is not None:
        raise UserInputError(f"--out {out}: it holds a benchmark with a different {differ}; "
                             "give another folder")


def _finished(out: str, method: str, seed: int) -> Trial | None:
    path = _trial_path(out, method, seed)
    try:
        with open(path, encoding="utf-8") as f:
            return Trial(**json.load(f))
    except FileNotFoundError:
        return None
    except (OSError, ValueError, TypeError) as e:
        raise UserInputError(f"{path}: unreadable trial: {e}") from None


def run_to_target_trials(scenario: Scenario, methods: Sequence[str], seeds: Iterable[int],
               max_evaluations: int, workers: int = 1, target: Target = 1.0,
               stop_at_target: bool = True, heldout_episodes: int = 0,
               manual: float | None = None, out: str | None = None) -> list[Trial]:
    """Every (method, seed) trial, in that order (methods outer); ``heldout_episodes`` and
    ``manual`` as in :func:`run_to_target`; ``out``: the benchmark folder (module
    docstring) the trials are kept in and resumed from."""
    check_target(target, manual, heldout_episodes)
    seed_list = [int(s) for s in seeds]
    keys = [(m, s) for m in methods for s in seed_list]
    done: dict[tuple[str, int], Trial] = {}
    if out is not None:
        open_folder(out, scenario, max_evaluations, target, stop_at_target,
                    heldout_episodes, manual)
        for key in keys:
            if (t := _finished(out, *key)) is not None:
                done[key] = t
        if done:
            log.info("%s: %d of %d trials finished before; running the other %d", out,
                     len(done), len(keys), len(keys) - len(done))
    todo = [k for k in keys if k not in done]
    jobs = {k: (scenario.to_json(), scenario.source, k[0], k[1], max_evaluations, target,
                stop_at_target, heldout_episodes, manual) for k in todo}

    def keep(key: tuple[str, int], trial: Trial) -> None:
        done[key] = trial
        if out is not None:
            atomic_write_json(_trial_path(out, *key), dataclasses.asdict(trial))

    if workers <= 1:
        for k in todo:
            keep(k, run_to_target(*jobs[k]))
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(run_to_target, *jobs[k]): k for k in todo}
            for f in as_completed(futures):
                keep(futures[f], f.result())
    return [done[k] for k in keys]


def summarise(trials: Sequence[Trial], methods: Sequence[str],
              also: Sequence[float] = ()) -> list[dict[str, Any]]:
    """One row per method, in the order given; for each reward in ``also`` (other targets,
    read from the trials' curves), ``also``: its ``target``, the trials that ``reached`` it
    and their ``median_evaluations``; ``rounds``: what the rounds did
    (:func:`~bt_search.experiments.round_stats.summarise_rounds`)."""
    rows = []
    for m in methods:
        mine = [t for t in trials if t.method == m]
        if not mine:
            continue
        hits = [t.evaluations_to_target for t in mine if t.evaluations_to_target is not None]
        rows.append({
            "method": m,
            "seeds": len(mine),
            "reached": len(hits),
            "median_evaluations_to_target": _median_int(hits),
            "median_final_reward": statistics.median(t.final_reward for t in mine),
            "median_heldout_reward": _median_or_none([t.heldout_reward for t in mine]),
            "mean_seconds": statistics.fmean(t.seconds for t in mine),
            "completed": (sum(t.heldout_info.get("completed") == 1.0 for t in mine)
                          if any("completed" in t.heldout_info for t in mine) else None),
            "also": [_also(mine, r) for r in also],
            # None for trials kept before rounds were recorded
            "rounds": (summarise_rounds([t.rounds for t in mine])
                       if all(t.rounds for t in mine) else None),
        })
    return rows


def _also(trials: Sequence[Trial], target: float) -> dict[str, Any]:
    hits = [n for t in trials if (n := evaluations_to(t, target)) is not None]
    return {"target": target, "reached": len(hits), "median_evaluations": _median_int(hits)}


def search_benchmark(scenario: Scenario, methods: Sequence[str], seeds: Iterable[int],
                     max_evaluations: int, workers: int = 1, target: Target = 1.0,
                     stop_at_target: bool = True,
                     heldout_episodes: int = 0) -> list[dict[str, Any]]:
    """Run every method on every seed within ``max_evaluations`` distinct evaluations and
    summarise: per method, ``method``, ``seeds``, ``reached`` (trials whose best reward got
    to ``target``), ``median_evaluations_to_target`` (over the trials that got there; None
    if none did), ``median_final_reward``, ``median_heldout_reward`` (the answers' on
    ``heldout_episodes`` held-out worlds; None when 0) and ``mean_seconds`` (per trial)."""
    methods = list(methods)
    manual = manual_heldout(scenario, heldout_episodes) if heldout_episodes > 0 else None
    trials = run_to_target_trials(scenario, methods, seeds, max_evaluations, workers, target,
                                  stop_at_target, heldout_episodes, manual)
    return summarise(trials, methods)


def format_table(rows: Sequence[dict[str, Any]]) -> str:
    """The rows of :func:`search_benchmark` as a Markdown table."""
    also = [a["target"] for a in rows[0].get("also", ())] if rows else []
    done = any(r.get("completed") is not None for r in rows)
    header = ("| method | reached | median evaluations to target | "
              + "".join(f"reached {_fmt(t)} | median evaluations to {_fmt(t)} | "
                        for t in also)
              + ("completed held out | " if done else "")
              + "median final reward | median held-out reward | mean seconds per trial |")
    lines = [header, "| --- " + "| ---: " * (5 + 2 * len(also) + done) + "|"]
    for r in rows:
        med = r["median_evaluations_to_target"]
        ho = r.get("median_heldout_reward")
        extra = "".join(f"{a['reached']}/{r['seeds']} | "
                        f"{'-' if a['median_evaluations'] is None else a['median_evaluations']}"
                        " | " for a in r.get("also", ()))
        if done:
            extra += f"{r.get('completed') or 0}/{r['seeds']} | "
        lines.append(f"| {r['method']} | {r['reached']}/{r['seeds']} | "
                     f"{'-' if med is None else med} | {extra}"
                     f"{_fmt(r['median_final_reward'])} | "
                     f"{'-' if ho is None else _fmt(ho)} | {r['mean_seconds']:.1f} |")
    return "\n".join(lines)


def _median_or_none(values: Sequence[float | None]) -> float | None:
    known = [v for v in values if v is not None]
    return statistics.median(known) if known else None


def _median_int(values: Sequence[int]) -> int | None:
    if not values:
        return None
    return round(statistics.median(values))


def _fmt(x: float) -> str:
    if not math.isfinite(x):
        return str(x)
    return f"{x:.4g}"
