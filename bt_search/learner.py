"""The behavior-tree learner (the paper's Alg. 1) and its comparison methods.

Rounds: in round i (from 1), MCDAGS runs when i is odd or i < ``initial_mcdags_rounds``,
otherwise simulated annealing starts from the best tree so far; shortcut subtrees from every
MCDAGS round accumulate and extend the grammar (``s -> z``); the global best is kept. The
learner owns the budget (distinct evaluations, wall time), the rounds and the event stream;
the searches only decide. It is anytime: a budget or a stop request ends it cleanly at an
evaluation boundary with the best tree so far.

The comparison methods are configurations of this one learner (``METHODS``).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any

import numpy as np

from bt_search.annealing import anneal
from bt_search.config import LearningConfig
from bt_search.evaluation import Evaluation, Evaluator, training_seeds
from bt_search.grammar import Grammar, RolloutPolicy, make_grammar
from bt_search.mcdags import DagSearch, random_search
from bt_search.scenario import Scenario
from bt_search.tree import Tree, action, parse, sequence, split_subtrees

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class MethodSettings:
    grammar: str  # grammar variant
    search: str  # "mcdags", "mcts", "random"
    annealing: bool
    restarts: bool = True


METHODS: dict[str, MethodSettings] = {
    "mcdags-sa": MethodSettings("structured", "mcdags", True),
    "mcdags": MethodSettings("structured", "mcdags", False),
    "mcts-sa": MethodSettings("structured", "mcts", True),
    "no-groups": MethodSettings("no_groups", "mcdags", True),
    "no-default": MethodSettings("no_default", "mcdags", True),
    "no-structure": MethodSettings("no_structure", "mcdags", True),
    "no-restarts": MethodSettings("structured", "mcdags", False, restarts=False),
    "random": MethodSettings("structured", "random", False),
}

Record = dict[str, Any]
"""One line of the progress log: a distinct evaluation."""


@dataclass(frozen=True)
class LearnResult:
    best_tree: str | None
    best_reward: float
    evaluations: int
    rounds: int
    stopped: str  # "rounds", "budget", "time" or "interrupted"
    shortcuts: tuple[str, ...]


class Learner:
    """Learns a tree for ``scenario`` with ``scenario.learning`` (method, budget, ...)."""

    def __init__(self, scenario: Scenario, *, executor: Executor | None = None,
                 runtime: str = "fast", preload: Iterable[Evaluation] = (),
                 on_evaluation: Callable[[Record], None] | None = None,
                 on_round: Callable[[Record], None] | None = None):
        self.scenario = scenario
        self.config: LearningConfig = scenario.learning
        self.settings = METHODS[self.config.method]
        self.seeds = training_seeds(scenario.seed, self.config.episodes_per_evaluation)
        self.evaluator = Evaluator(scenario.task_id, scenario.task_params, self.seeds,
                                   executor, runtime, self.config.evaluation_timeout_s)
        self.evaluator.preload(preload)
        self.on_evaluation = on_evaluation
        self.on_round = on_round
        self.stop_requested = False
        self.best_tree: str | None = None
        self.best_reward = -math.inf
        self.round = 0
        self.phase = ""
        self.count = 0
        self._started = 0.0
        self._stopped = ""
        self.base_grammar = self._grammar()
        self.rollout = RolloutPolicy(self.config.shortcut_weight, self.config.length_bias)
        default = self.base_grammar.default_action
        self.default_subtree: Tree | None = sequence(action(default)) if default else None

    def _grammar(self) -> Grammar:
        sc = self.scenario
        return make_grammar(self.settings.grammar, sc.groups, sc.default_action,
                            max_length=self.config.max_length)

    # --- budget and events -----------------------------------------------------------------
    def evaluate(self, texts: Sequence[str]) -> list[Evaluation]:
        """Evaluate in order, stopping at the budget (distinct evaluations, time, stop)."""
        cfg = self.config
        if self.stop_requested:
            self._stopped = "interrupted"
            return []
        if cfg.max_seconds is not None and time.monotonic() - self._started > cfg.max_seconds:
            self._stopped = "time"
            return []
        cut = len(texts)
        if cfg.max_evaluations is not None:
            room = cfg.max_evaluations - self.count
            fresh: set[str] = set()
            for k, t in enumerate(texts):
                if t not in self.evaluator.cache and t not in fresh:
                    if len(fresh) >= room:
                        cut = k
                        self._stopped = "budget"
                        break
                    fresh.add(t)
        return self.evaluator.evaluate_many(list(texts[:cut]), self._record)

    def _record(self, ev: Evaluation) -> None:
        self.count += 1
        if ev.reward > self.best_reward:
            self.best_reward, self.best_tree = ev.reward, ev.tree
        if self.on_evaluation is not None:
            rec: Record = {"evaluation": self.count, "round": self.round, "phase": self.phase,
                           "reward": ev.reward, "best_reward": self.best_reward}
            rec.update(ev.to_record())
            self.on_evaluation(rec)

    def _exhausted(self) -> bool:
        return bool(self._stopped)

    # --- Algorithm 1 --------------------------------------------------------------------------
    def run(self) -> LearnResult:
        cfg, st = self.config, self.settings
        self._started = time.monotonic()
        shortcuts: list[Tree] = []
        grammar = self.base_grammar
        persistent: DagSearch | None = None
        root_seq = np.random.SeedSequence([self.scenario.seed, 0x5EA])
        for i in range(1, cfg.rounds + 1):
            self.round = i
            rng = np.random.default_rng(root_seq.spawn(1)[0])
            use_sa = st.annealing and not (i % 2 == 1 or i < cfg.initial_mcdags_rounds)
            if use_sa and self.best_tree is not None and shortcuts:
                self.phase = "sa"
                self._anneal(shortcuts, rng)
            elif st.search == "random":
                self.phase = "random"
                random_search(grammar, rng, cfg.samples_per_round, self.evaluate,
                              cfg.batch_size, self.rollout)
            else:
                self.phase = st.search
                if st.restarts or persistent is None:
                    persistent = self._search(grammar, rng)
                result = persistent.run(cfg.samples_per_round, self.evaluate, cfg.batch_size)
                if st.restarts:
                    for z in result.shortcuts:
                        if z not in shortcuts:
                            shortcuts.append(z)
                    grammar = self.base_grammar.with_shortcuts(shortcuts)
            if self.on_round is not None:
                self.on_round({"round": i, "phase": self.phase, "evaluations": self.count,
                               "best_reward": self.best_reward, "best_tree": self.best_tree,
                               "shortcuts": len(shortcuts)})
            if self._exhausted():
                break
        return LearnResult(self.best_tree, self.best_reward, self.count, self.round,
                           self._stopped or "rounds", tuple(str(z) for z in shortcuts))

    def _search(self, grammar: Grammar, rng: np.random.Generator) -> DagSearch:
        cfg = self.config
        return DagSearch(grammar, rng, uct_c=cfg.uct_c,
                         transpositions=self.settings.search == "mcdags",
                         backward_depth=cfg.backward_depth, backward_max=cfg.backward_max,
                         backprop=cfg.backprop, rollout=self.rollout,
                         default_subtree=str(self.default_subtree) if self.default_subtree
                         else None)

    def _anneal(self, shortcuts: list[Tree], rng: np.random.Generator) -> None:
        cfg = self.config
        assert self.best_tree is not None
        subs = list(split_subtrees(parse(self.best_tree)))
        if self.default_subtree is not None and subs and subs[-1] == self.default_subtree:
            subs.pop()
        if not subs:
            return
        anneal(subs, self.best_reward, shortcuts, self.evaluate, rng,
               iterations=cfg.sa_iterations, initial_temperature=cfg.sa_initial_temperature,
               patience=cfg.sa_patience, default_subtree=self.default_subtree,
               batch=cfg.batch_size)
