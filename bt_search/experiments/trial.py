"""One trial of an experiment (:mod:`bt_search.experiments.experiment`), as a worker process
runs it: learn (or resume) in the trial's run folder, take the answer as ``learn`` does,
evaluate it on the held-out worlds and write the trial's ``best.json``."""

from __future__ import annotations

import json
import logging
import os
import time
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from bt_search.evaluation.evaluator import held_out, held_out_floor
from bt_search.evaluation.stats import ratio
from bt_search.io.plots import row_key
from bt_search.io.run_folder import FORMAT_VERSION, PROGRESS, RUN, ResumeMismatch, RunFolder
from bt_search.scenario.loader import Scenario, scenario_from_mapping
from bt_search.search.learner import Learner
from bt_search.search.settings import VARIANTS
from bt_search.search.summary import summarise_run

__all__ = ["TrialJob", "round_counts", "run_experiment_trial"]

log = logging.getLogger(__name__)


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
    variant: str = "ours"
    """The settings variant (:data:`~bt_search.search.settings.VARIANTS`)."""

    def scenario(self) -> Scenario:
        base = scenario_from_mapping(json.loads(self.scenario_json), self.source)
        sc = base.with_seed(base.seed + self.trial)
        return sc.with_learning(sc.learning.replace(method=self.method,
                                                    max_evaluations=self.max_evaluations,
                                                    **VARIANTS[self.variant][1]))

    @property
    def key(self) -> str:
        """The trial's row in the tables (``mcdags-sa``, ``mcdags-sa@paper``)."""
        return row_key(self.method, self.variant)


def _can_resume(folder: str, run: Mapping[str, Any]) -> bool:
    try:
        with open(os.path.join(folder, RUN), encoding="utf-8") as f:
            old = json.load(f)
    except (OSError, ValueError):
        return False
    return (isinstance(old, dict) and old.get("version") == FORMAT_VERSION
            and old.get("scenario") == run["scenario"]
            and os.path.exists(os.path.join(folder, PROGRESS)))


def run_experiment_trial(job: TrialJob) -> dict[str, Any]:
    """Run (or resume) one trial in ``job.folder``, take its answer (as ``learn`` does),
    evaluate that tree on the held-out worlds, and write the trial's ``best.json``: the
    run's ``best.json`` keys plus ``trial``, ``resumed``, ``seconds``, ``heldout_*``,
    ``manual_tree``, ``manual_heldout_*`` and ``normalized`` (held-out, over the manual
    design's). Returns it."""
    sc = job.scenario()
    where: dict[str, Any] = {"method": job.method, "trial": job.trial}
    if job.variant != "ours":
        where["variant"] = job.variant
    run = {"version": FORMAT_VERSION, "scenario": dict(sc.raw), "source": sc.source,
           "runtime": "fast", "experiment": where}
    started = time.monotonic()
    resume = _can_resume(job.folder, run)
    while True:
        folder = RunFolder(job.folder, run)
        preload = folder.resume() if resume else []
        if not resume:
            folder.start()
        phase_evaluations: Counter[str] = Counter()

        def on_evaluation(record: dict[str, Any], folder: RunFolder = folder,
                          counts: Counter[str] = phase_evaluations) -> None:
            counts[str(record["phase"])] += 1
            folder.on_evaluation(record)

        learner = Learner(sc, preload=preload, on_evaluation=on_evaluation,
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
    answer = summarise_run(learner, result)
    best = answer.to_dict()
    best.update(trial=job.trial, variant=job.variant, resumed=bool(preload),
                seconds=round(time.monotonic() - started, 3),
                heldout_episodes=job.heldout_episodes, heldout_seed=job.heldout_seed,
                heldout_mean=None, heldout_sem=None, manual_tree=None,
                manual_heldout_mean=None, manual_heldout_sem=None, normalized=None,
                **round_counts(learner.round_phases, phase_evaluations))
    if answer.tree is not None:
        ho = held_out(sc.task_id, sc.task_params, str(answer.tree), job.heldout_episodes,
                      job.heldout_seed)
        best["heldout_mean"], best["heldout_sem"] = ho["mean"], ho["sem"]
    manual = sc.task.manual_tree
    if manual is not None:
        best["manual_tree"] = str(manual)
        if job.manual_heldout is not None:
            best["manual_heldout_mean"] = job.manual_heldout["mean"]
            best["manual_heldout_sem"] = job.manual_heldout["sem"]
            floor = held_out_floor(sc.task_id, sc.task_params, job.heldout_episodes,
                                   job.heldout_seed)
            best["normalized"] = ratio(best["heldout_mean"], job.manual_heldout["mean"], floor)
    folder.checkpoint({"round": result.rounds, "best_reward": result.best_reward},
                      done=result.stopped != "interrupted")
    folder.write_best(best)
    return best


def round_counts(phases: Sequence[str], evaluations: Mapping[str, int]) -> dict[str, Any]:
    """A trial's ``mcdags_rounds`` and ``sa_rounds`` (rounds that ran MCDAGS, SA), the
    rounds per search (``round_phases``) and the distinct evaluations per phase
    (``phase_evaluations``, climbs included), from the learner's round list and log."""
    rounds = Counter(phases)
    return {"mcdags_rounds": rounds.get("mcdags", 0), "sa_rounds": rounds.get("sa", 0),
            "round_phases": dict(sorted(rounds.items())),
            "phase_evaluations": dict(sorted(evaluations.items()))}
