"""A finished learn run's answer: the one summary ``learn``, ``experiment`` and ``bench``
share.

:func:`summarise_run` turns a finished :class:`~bt_search.search.learner.Learner` run into a
:class:`RunResult`: the tree chosen among the top candidates on validation worlds (when
``learning.validation_episodes`` > 0; see :mod:`bt_search.search.selection`), else the
search's best; the manual design's reward on the training worlds and, with validation, on
the same validation worlds; the reward normalised by the manual design's; and the search's
raw best. :meth:`RunResult.to_dict` is a run's ``best.json``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from bt_search.evaluation.stats import ratio
from bt_search.search.learner import Learner
from bt_search.search.selection import select
from bt_search.search.stopping import SkipFinalChoice, StopSwitch
from bt_search.search.types import LearnResult
from bt_search.tasks.base import idle_tree
from bt_search.tree.model import Tree, parse


@dataclass(frozen=True)
class RunResult:
    """The answer of a learn run.

    ``tree``/``reward``: the run's answer, a :class:`~bt_search.tree.model.Tree` (its
    ``str()`` is the canonical text), and its f(b) on the training worlds (None/-inf when
    nothing was evaluated). ``normalized_reward``: with validation, the answer's validation
    reward over the manual design's on the same worlds; otherwise (or when that reference is
    0) its training reward over the manual design's; None without a manual design.
    ``search_best_tree``/``search_best_reward``: the search's raw best, a Tree too (the
    answer itself when no validation choice was made). ``validated`` says whether one was
    made; only then are the ``validation_*`` fields set (``validation_candidates``: rows of
    tree text, training and validation reward). ``final_choice_skipped``: the final choice was due
    but skipped on request (a second Ctrl-C), so the answer is the search's best.
    ``folder``: the run folder, when one was written; ``source``: the scenario's file;
    ``task_id``: its task. ``raced``: with ``learning.race_episodes``, how many of the
    distinct evaluations stopped early (:mod:`bt_search.evaluation.racing`); else None.
    """

    tree: Tree | None
    reward: float
    method: str
    seed: int
    scenario: str
    evaluations: int
    rounds: int
    stopped: str
    training_seeds: tuple[int, ...]
    reconstructed: str | None
    manual_reward: float | None
    normalized_reward: float | None
    search_best_tree: Tree | None
    search_best_reward: float
    validated: bool = False
    validation_reward: float | None = None
    validation_episodes: int | None = None
    validation_candidates: tuple[tuple[str, float, float], ...] = ()
    manual_validation_reward: float | None = None
    folder: str | None = None
    final_choice_skipped: bool = False
    source: str = ""
    task_id: str = ""
    raced: int | None = None

    def to_dict(self) -> dict[str, Any]:
        """The run's ``best.json``: the fields above but ``validated``, ``folder``,
        ``source`` and ``task_id``; the ``search_best_*`` and ``validation_*`` keys only
        when a validation choice was made, ``final_choice: "skipped"`` only when it was.
        Trees are written as their text."""
        out: dict[str, Any] = {
            "tree": _text(self.tree), "reward": self.reward, "method": self.method,
            "seed": self.seed, "scenario": self.scenario, "evaluations": self.evaluations,
            "rounds": self.rounds,
            "stopped": self.stopped, "training_seeds": list(self.training_seeds),
            "reconstructed": self.reconstructed, "manual_reward": self.manual_reward,
            "normalized_reward": self.normalized_reward,
        }
        if self.validated:
            out.update(search_best_tree=_text(self.search_best_tree),
                       search_best_reward=self.search_best_reward,
                       validation_reward=self.validation_reward,
                       validation_episodes=self.validation_episodes,
                       validation_candidates=[list(c) for c in self.validation_candidates])
            if self.manual_validation_reward is not None:
                out["manual_validation_reward"] = self.manual_validation_reward
        if self.final_choice_skipped:
            out["final_choice"] = "skipped"
        if self.raced is not None:
            out["raced"] = self.raced
        return out


def _text(tree: Tree | None) -> str | None:
    return None if tree is None else str(tree)


def _tree(text: str | None) -> Tree | None:
    return None if text is None else parse(text)


def summarise_run(learner: Learner, result: LearnResult,
                  stop: StopSwitch | None = None) -> RunResult:
    """The answer of ``learner``'s finished run ``result``. With validation, the top
    candidates and the manual design are scored on the learner's executor and runtime; the
    manual design is also scored on the training worlds (a cache entry, not a logged
    evaluation). Deterministic given the run. With ``stop``, the final choice is announced
    (with an estimate of its time) and a skip request abandons it: the answer is then the
    search's best, ``final_choice_skipped``."""
    sc, cfg = learner.scenario, learner.config
    manual = sc.task.manual_tree
    pool = learner.shortlist(cfg.validation_candidates)  # what the search evaluated
    manual_ref = learner.evaluator.evaluate(str(manual)) if manual is not None else None
    tree, reward = result.best_tree, result.best_reward
    validation: dict[str, Any] = {}
    skipped = False
    if cfg.validation_episodes and result.best_tree is not None:
        trees = min(cfg.validation_candidates, len(pool)) + (manual is not None)
        evaluator = learner.evaluator
        used = learner.worlds.evaluators
        per_episode = sum(e.seconds for e in used) / max(1, sum(e.episodes for e in used))
        try:
            with (stop or StopSwitch()).final_choice(
                    candidates=trees - (manual is not None), manual=manual is not None,
                    episodes=cfg.validation_episodes,
                    seconds=per_episode * trees * cfg.validation_episodes):
                sel = select({}, sc.task_id, sc.task_params, sc.seed, learner.worlds.seeds,
                             cfg.validation_episodes, cfg.validation_candidates,
                             evaluator.executor, evaluator.runtime,
                             reference=None if manual is None else str(manual),
                             shortlist=pool)
        except SkipFinalChoice:
            sel, skipped = None, True
        if sel is not None:
            tree, reward = sel.tree, sel.training_reward
            validation = {"validated": True, "validation_reward": sel.validation_reward,
                          "validation_episodes": cfg.validation_episodes,
                          "validation_candidates": sel.candidates,
                          "manual_validation_reward": sel.reference_reward}
    ev = learner.worlds.lookup(tree) if tree else None
    normalized = None
    if manual_ref is not None:
        idle = idle_tree(sc.task)
        floor = 0.0 if idle is None else learner.evaluator.evaluate(str(idle)).reward
        normalized = (ratio(validation["validation_reward"], validation[
            "manual_validation_reward"], floor) if validation.get("manual_validation_reward")
            else ratio(reward, manual_ref.reward, floor))
    return RunResult(
        tree=_tree(tree), reward=reward, method=cfg.method, seed=sc.seed, scenario=sc.name,
        evaluations=result.evaluations, rounds=result.rounds, stopped=result.stopped,
        training_seeds=learner.worlds.seeds, reconstructed=ev.reconstructed if ev else None,
        manual_reward=None if manual_ref is None else manual_ref.reward,
        normalized_reward=normalized, search_best_tree=_tree(result.best_tree),
        search_best_reward=result.best_reward, final_choice_skipped=skipped,
        source=getattr(sc, "source", ""), task_id=sc.task_id,
        raced=sum(e.raced for e in learner.worlds.evaluators) if cfg.race_episodes else None,
        **validation)

