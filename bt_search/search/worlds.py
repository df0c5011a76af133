"""The training worlds of a learn run: one fixed set, or a fresh set every few rounds.

f(b) is a tree's mean return over ``episodes_per_evaluation`` training worlds (common random
numbers: every tree a round compares sees the same worlds). With ``rotate_worlds: N`` the
run draws a new set every N rounds (set ``k`` from the run seed and ``k``; set 0 is the one
a run without rotation uses throughout), so a search of R rounds learns from R/N sets
instead of one, and a tree that wins only by exploiting one set's layouts stops winning
when the set changes. Each set has its own evaluator and cache (a tree's reward on one set
does not compare with its reward on another); the learner carries its incumbent across a
change by evaluating it on the new set, and a GP method's whole population with it
(:meth:`bt_search.search.learner.Learner._rotate`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from concurrent.futures import Executor
from typing import Any

from bt_search.evaluation.evaluator import Evaluation, Evaluator, training_seeds
from bt_search.search.selection import top_by_reward
from bt_search.search.settings import LearningConfig


class TrainingWorlds:
    """The evaluators of a run's sets of training worlds, made on first use."""

    def __init__(self, task_id: str, task_params: Mapping[str, Any], run_seed: int,
                 config: LearningConfig, executor: Executor | None, runtime: str,
                 preload: Iterable[Evaluation] = ()):
        self.task_id, self.task_params, self.run_seed = task_id, task_params, run_seed
        self.config = config
        self.executor, self.runtime = executor, runtime
        self._preload: dict[int, list[Evaluation]] = {}
        for ev in preload:
            self._preload.setdefault(ev.block, []).append(ev)
        self._evaluators: dict[int, Evaluator] = {}

    def evaluator(self, block: int) -> Evaluator:
        """The evaluator on set ``block`` (with a resumed log's evaluations on it to
        replay)."""
        ev = self._evaluators.get(block)
        if ev is None:
            cfg = self.config
            ev = Evaluator(self.task_id, self.task_params,
                           training_seeds(self.run_seed, cfg.episodes_per_evaluation, block),
                           self.executor, self.runtime, cfg.evaluation_timeout_s, block)
            ev.preload(self._preload.pop(block, ()))
            self._evaluators[block] = ev
        return ev

    @property
    def evaluators(self) -> list[Evaluator]:
        """The evaluator of every set used so far, in order."""
        return [self._evaluators[b] for b in sorted(self._evaluators)]

    @property
    def seeds(self) -> tuple[int, ...]:
        """Every training world evaluated on so far, set by set."""
        return tuple(s for ev in self.evaluators for s in ev.seeds)

    def lookup(self, tree: str) -> Evaluation | None:
        """``tree``'s evaluation on the latest set it was evaluated on."""
        for ev in reversed(self.evaluators):
            hit = ev.cache.get(tree)
            if hit is not None:
                return hit
        return None

    def confirmed(self, tree: str) -> tuple[float, int]:
        """``tree``'s mean return over the sets after the first it was evaluated on, and how
        many such sets there are (0: only one; the mean is then its first set's). The first
        set is the one whose search picked it, the best of many noisy draws on those worlds,
        so only later sets judge it without that bias."""
        first: float | None = None
        total, worlds, sets = 0.0, 0, 0
        for ev in self.evaluators:
            hit = ev.cache.get(tree)
            if hit is None:
                continue
            if first is None:
                first = hit.reward
                continue
            n = len(hit.rewards) or len(ev.seeds)  # a failed evaluation: every world
            total += hit.reward * n
            worlds += n
            sets += 1
        if first is None:
            return -math.inf, 0
        return (total / worlds if worlds else first), sets

    def promising(self, candidates: Sequence[str], n: int) -> list[str]:
        """The ``n`` most promising distinct ``candidates`` (oldest first in the list): those
        confirmed on a later set first, by their :meth:`confirmed` mean, then the others by
        their first set's (ties: the latest candidate first)."""
        latest = list(dict.fromkeys(reversed(candidates)))
        order = {t: k for k, t in enumerate(latest)}
        stats = {t: self.confirmed(t) for t in latest}
        ranked = sorted((t for t in latest if stats[t][0] > -math.inf),
                        key=lambda t: (stats[t][1] == 0, -stats[t][0], order[t]))
        return ranked[:n]

    def shortlist(self, n: int, candidates: Sequence[str]) -> list[Evaluation]:
        """The final choice's ``n`` candidates. On one set (without rotation, or a run that
        ended on its first set): the ``n`` distinct trees with the highest training reward.
        On several, whose rewards do not compare: the ``n`` most :meth:`promising` of
        ``candidates`` (the learner's round bests and incumbents, oldest first)."""
        if len(self._evaluators) <= 1:  # without rotation, or stopped on the first set
            return top_by_reward(self.evaluator(0).cache, n)
        out = [self.lookup(t) for t in self.promising(candidates, len(candidates))]
        return [ev for ev in out if ev is not None and not ev.failed][:n]
