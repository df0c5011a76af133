"""The behavior-tree learner (the paper's Alg. 1) and its comparison methods.

Rounds (:func:`is_sa_round`): rounds 1 to ``initial_mcdags_rounds`` run MCDAGS, then the
rounds alternate, simulated annealing from the best tree so far in the odd rounds and MCDAGS
in the even ones (the authors' code; the design notes compare it with the paper's Alg. 1).
Shortcut subtrees from the MCDAGS rounds are retained and extend the grammar
(``s -> z``); the global best is kept. Every MCDAGS round starts a new, empty DAG (Alg. 2,
line 2) over the updated grammar. The learner owns the budget (distinct evaluations, wall
time), the rounds and the event stream; the searches only decide. It is anytime: a budget
or a stop request ends it cleanly at an evaluation boundary with the best tree so far.

The retained set of shortcut subtrees and its epochs: :mod:`bt_search.search.retained`.

With ``climb_literals > 0``, every round ends with hill climbing (``bt_search.search.climb``)
from the incumbent: the better of the round's best and the best since the last reset (the
global best without restarts; each round's own best for ``random-climb``). Its best takes
part in the retained set like the round's. A tree a climb ended at as a local optimum is
not climbed from again. Off by default (the paper's Alg. 1).

The comparison methods are configurations of this one learner (the table
``bt_search.search.methods.METHODS``): the paper's seven and random search, plus
``random-climb`` (random search whose every round's best is climbed from), which measures
what the search adds to the climbing.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import Executor
from functools import partial
from typing import Any

import numpy as np

from bt_search.evaluation.evaluator import Evaluation
from bt_search.evaluation.racing import Race
from bt_search.grammar.core import Grammar, make_grammar
from bt_search.grammar.reconstruction import Reconstruction
from bt_search.grammar.rollout import RolloutPolicy
from bt_search.search.annealing import anneal, state_of
from bt_search.search.climb import climb, small_rules
from bt_search.search.gp import GeneticSearch
from bt_search.search.gp_methods import GP_SEARCHES, make_genetic_search
from bt_search.search.inner_moves import regrow_move, sa_moves
from bt_search.search.mcdags import DagSearch
from bt_search.search.methods import METHODS
from bt_search.search.problem import LearningProblem
from bt_search.search.random_search import random_search
from bt_search.search.reference import reference_reward
from bt_search.search.retained import RetainedSet
from bt_search.search.settings import LearningConfig
from bt_search.search.subtree_moves import node_edits
from bt_search.search.types import LearnResult
from bt_search.search.worlds import TrainingWorlds
from bt_search.tree.model import Kind, Tree, action, parse, sequence, split_subtrees

Record = dict[str, Any]
"""One line of the progress log: a distinct evaluation."""


def is_sa_round(i: int, initial_mcdags_rounds: int) -> bool:
    """Is round ``i`` (from 1) an SA round of a method with annealing? Not in the first
    ``initial_mcdags_rounds`` rounds; after them, every odd round is (the authors' schedule:
    with 0-based rounds r, MCDAGS when r < 10 or r is odd)."""
    return i > initial_mcdags_rounds and i % 2 == 1


RESCORED = 4
"""Candidates evaluated on each new set of training worlds (``rotate_worlds``)."""


class Learner:
    """Learns a tree for ``scenario`` with ``scenario.learning`` (method, budget, ...).

    ``on_round`` gets one record per round: ``round``; ``phase``, the last thing it did
    (``climb`` after a climb) and ``search``, its search (``sa``, ``mcdags``, ...);
    ``evaluations`` so far and ``distinct``, this round's; ``best_before`` and
    ``best_reward``, the best reward at its start and end; ``best_tree``; ``shortcuts``,
    the retained subtrees after it; ``reset``, whether it cleared them."""

    def __init__(self, scenario: LearningProblem, *, executor: Executor | None = None,
                 runtime: str = "fast", preload: Iterable[Evaluation] = (),
                 on_evaluation: Callable[[Record], None] | None = None,
                 on_round: Callable[[Record], None] | None = None,
                 spent_seconds: float = 0.0):
        preload = list(preload)
        self.scenario = scenario
        self.config: LearningConfig = scenario.learning
        self.settings = METHODS[self.config.method]
        self.worlds = TrainingWorlds(scenario.task_id, scenario.task_params, scenario.seed,
                                     self.config, executor, runtime, preload)
        self.evaluator = self.worlds.evaluator(0)
        """The evaluator on the training worlds the run evaluates on now (its ``block``)."""
        self.candidates: list[str] = []
        """Each round's best tree and the incumbent at its end, in order (with rotating
        worlds, the final choice's shortlist: :meth:`shortlist`)."""
        self._rescoring = False
        self.on_evaluation = on_evaluation
        self.on_round = on_round
        self.stop_requested = False
        self.best_tree: str | None = None
        self.best_reward = -math.inf
        self.round = 0
        self.phase = ""
        self.count = 0
        self._started = 0.0
        # resuming: the time earlier sessions searched counts towards max_seconds, and the
        # replay of the preloaded evaluations does not (the clock restarts after it)
        self.spent_seconds = spent_seconds
        self._replayed = len(preload)
        self._stopped = ""
        self.base_grammar = self._grammar()
        cfg = self.config
        self._reconstruct = Reconstruction(self.base_grammar, cfg.reconstruction == "grammar")
        self.rollout = RolloutPolicy(cfg.shortcut_weight, cfg.length_bias, cfg.guarded_weight,
                                     cfg.incumbent_weight)
        self.retained = RetainedSet(cfg.max_shortcuts, cfg.shortcut_reset, self._keeps)
        default = self.base_grammar.default_action
        self.default_subtree: Tree | None = sequence(action(default)) if default else None
        self._rules: list[Tree] | None = None  # small rules for climbing, built on first use
        self.reference = 0.0
        """The reward a rollout must beat to add backward edges (``improvement_reference``;
        for ``idle``, set when the run starts)."""
        self._optima: set[str] = set()  # trees a climb ended at a local optimum of
        self.round_phases: list[str] = []
        """The search each round that ran used (``mcdags``, ``mcts``, ``sa``, ``random``, a
        GP search), its climb aside: an SA round falls back to the method's search while
        there is no best tree or no retained shortcut. A round the budget ended before it
        evaluated a new tree is not listed."""

    def shortlist(self, n: int) -> list[Evaluation]:
        """The final choice's ``n`` candidates (:meth:`TrainingWorlds.shortlist`)."""
        return self.worlds.shortlist(n, self.candidates)

    def _rotate(self, block: int, genetic: GeneticSearch | None = None) -> None:
        """Move to the training worlds of set ``block``. The last round's best and incumbent,
        the :data:`RESCORED` most promising candidates
        (:meth:`~bt_search.search.worlds.TrainingWorlds.promising`) and the best tree since
        the last reset are evaluated on the new worlds (distinct evaluations, in the
        budget); the incumbent becomes the most promising of them (a tree confirmed on
        later sets first, by its mean there), and every later comparison is made on the
        new worlds. A GP method's population (``genetic``) is then re-evaluated there too
        (:meth:`GeneticSearch.rescore`), unless the budget already ended: its selection
        must compare fitness from one set. Neither re-score sets the run's best itself."""
        self.evaluator = self.worlds.evaluator(block)
        self._optima.clear()  # a local optimum on the old worlds may not be one now
        newest = self.candidates[-2:]  # the last round's best and incumbent: to confirm
        ranked = list(dict.fromkeys([*newest, *self.worlds.promising(self.candidates,
                                                                     RESCORED)]))
        epoch = self.retained.epoch_best[0]
        tracked = ranked if epoch is None else list(dict.fromkeys([*ranked, epoch]))
        self.phase = "rescore"
        self._rescoring = True
        try:
            got = {ev.tree: ev.reward for ev in self.evaluate(tracked)} if tracked else {}
            if genetic is not None and genetic.population and not self._exhausted():
                genetic.rescore(self.evaluate, self.config.batch_size)
        finally:
            self._rescoring = False
        scored = [t for t in ranked if t in got]
        if scored:
            best = self.worlds.promising(scored, 1)[0]
            self.best_tree, self.best_reward = best, got[best]
        if epoch is not None and epoch in got:
            self.retained.epoch_best = (epoch, got[epoch])

    def _grammar(self) -> Grammar:
        sc = self.scenario
        return make_grammar(self.settings.grammar, sc.groups, sc.default_action,
                            max_length=self.config.max_length, declared=sc.grammar)

    # --- budget and events -----------------------------------------------------------------
    def evaluate(self, texts: Sequence[str]) -> list[Evaluation]:
        """Evaluate in order, stopping at the budget (distinct evaluations, time, stop)."""
        cfg = self.config
        if self.stop_requested:
            self._stopped = "interrupted"
            return []
        if (cfg.max_seconds is not None and self.count >= self._replayed
                and self.elapsed_seconds() > cfg.max_seconds):
            self._stopped = "time"
            return []
        if cfg.stop_reward is not None and self.best_reward >= cfg.stop_reward:
            self._stopped = "target"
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
        return self.evaluator.evaluate_many(list(texts[:cut]), self._record, self._race())

    def _race(self) -> Race | None:
        """The race the next batch runs (:mod:`bt_search.evaluation.racing`): against the
        best reward, when ``race_episodes`` is set, there is a best and the learner is not
        re-scoring on new worlds (after a re-score the best is the new worlds' own:
        :meth:`_rotate`, whose budget running out ends the run)."""
        cfg = self.config
        if not cfg.race_episodes or self._rescoring or not math.isfinite(self.best_reward):
            return None
        return (cfg.race_episodes, cfg.race_sigmas, self.best_reward)

    def elapsed_seconds(self) -> float:
        """The run's search time so far: ``spent_seconds`` plus this session's, the replay
        of a resumed run's log excluded."""
        return self.spent_seconds + time.monotonic() - self._started

    def _record(self, ev: Evaluation) -> None:
        self.count += 1
        if self.count == self._replayed:
            self._started = time.monotonic()
        if ev.reward > self.best_reward and not self._rescoring:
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
        shortcuts = self.retained.subtrees  # the retained set's list, updated in place
        grammar = self.base_grammar
        persistent: DagSearch | None = None
        genetic: GeneticSearch | None = None  # the GP methods' population, kept across rounds
        root_seq = np.random.SeedSequence([self.scenario.seed, 0x5EA])
        self.reference = self._reference_reward()
        for i in range(1, cfg.rounds + 1):
            self.round = i
            rng = np.random.default_rng(root_seq.spawn(1)[0])
            if cfg.rotate_worlds and (i - 1) // cfg.rotate_worlds != self.evaluator.block:
                self._rotate((i - 1) // cfg.rotate_worlds, genetic)
                if self._exhausted():
                    break
            use_sa = st.annealing and is_sa_round(i, cfg.initial_mcdags_rounds)
            count_before, best_before = self.count, self.best_reward
            found: list[tuple[Tree, float]] = []
            round_best: tuple[str | None, float] = (None, -math.inf)
            if use_sa and self.best_tree is not None and shortcuts:
                self.phase = "sa"
                round_best = self._anneal(shortcuts, rng)
            elif st.search == "random":
                self.phase = "random"
                result = random_search(grammar, rng, cfg.samples_per_round, self.evaluate,
                                       cfg.batch_size, self.rollout)
                round_best = (result.best_tree, result.best_reward)
            elif st.search in GP_SEARCHES:
                self.phase = st.search
                genetic = genetic or make_genetic_search(st.search, grammar, cfg, rng,
                                                         self.rollout)
                result = genetic.run(cfg.samples_per_round, self.evaluate, cfg.batch_size)
                round_best = (result.best_tree, result.best_reward)
            else:
                self.phase = st.search
                if st.restarts or persistent is None:
                    persistent = self._search(grammar, rng)
                    if self.retained.epoch_best[0] is not None:
                        ev = self.evaluator.cache[self.retained.epoch_best[0]]
                        persistent.set_incumbent(self.b_prime(ev), ev.reward)
                result = persistent.run(cfg.samples_per_round, self.evaluate, cfg.batch_size)
                found = list(zip(result.shortcuts, result.shortcut_rewards, strict=True))
                round_best = (result.best_tree, result.best_reward)
            searched = self.phase  # the round's search, before any climb
            if self.count > count_before or not self._exhausted():
                self.round_phases.append(searched)
            if cfg.climb_literals and st.climbing and not self._exhausted():
                round_best = self._climb(round_best, i)
            reset = False
            if st.restarts and st.search != "random":
                reset = self.retained.update(found, round_best, i, self._subtrees_of)
                grammar = self.base_grammar.with_shortcuts(shortcuts)
            self.candidates += [t for t in (round_best[0], self.best_tree) if t is not None]
            if self.on_round is not None:
                self.on_round({"round": i, "phase": self.phase, "search": searched,
                               "evaluations": self.count,
                               "distinct": self.count - count_before,
                               "best_reward": self.best_reward, "best_tree": self.best_tree,
                               "best_before": best_before if best_before > -math.inf else None,
                               "shortcuts": len(shortcuts), "reset": reset})
            if self._exhausted():
                break
        return LearnResult(self.best_tree, self.best_reward, self.count, self.round,
                           self._stopped or "rounds", tuple(str(z) for z in shortcuts))

    def b_prime(self, ev: Evaluation) -> str:
        """The reconstructed tree b' search goes on from after ``ev`` (SA's state, the climb's,
        the shortcuts split from the best tree): ``ev``'s own, or under a declared grammar
        with ``reconstruction: grammar`` the nearest tree between it and ``ev``'s tree that
        the grammar derives (:mod:`bt_search.grammar.reconstruction`)."""
        return self._reconstruct(ev.tree, ev.reconstructed)

    def _reference_reward(self) -> float:
        """The improvement reference (:func:`~bt_search.search.reference.reference_reward`),
        its evaluation logged as the phase ``reference``."""
        self.phase = "reference"
        return reference_reward(self.config.improvement_reference, self.scenario.task,
                                self.scenario.task_id, self.evaluate)

    # --- the retained set of shortcut subtrees ------------------------------------------------
    def _keeps(self, z: Tree) -> bool:
        """Does the retained set keep ``z``? Not the default subtree, nor one without an
        action (unless the grammar keeps it bare)."""
        return z != self.default_subtree and bool(z.leaf_names(Kind.ACTION)
                                                  or self.base_grammar.keeps_bare(z))

    def _subtrees_of(self, tree: str) -> tuple[Tree, ...]:
        """The level-1 subtrees of an evaluated tree's b'."""
        return split_subtrees(parse(self.b_prime(self.evaluator.cache[tree])))

    def _climb(self, round_best: tuple[str | None, float],
               round_: int) -> tuple[str | None, float]:
        """Hill climbing (``bt_search.search.climb``) from the incumbent: the better of the round's
        best and the best since the last reset (the global best without restarts), unless
        a climb already ended at a local optimum there. Returns the round's best, updated."""
        cfg = self.config
        st = self.settings
        if st.search == "random":  # random restarts: climb from each round's best
            start = round_best[0]
        elif st.restarts:
            start = max(round_best, self.retained.epoch_best, key=lambda tf: tf[1])[0]
        else:
            start = self.best_tree
        if start is None or start in self._optima:
            return round_best
        if self._rules is None:
            self._rules = small_rules(self.base_grammar, cfg.climb_literals)
        self.phase = "climb"
        result = climb(self.evaluator.cache[start], self._rules, self.evaluate,
                       np.random.default_rng([self.scenario.seed, 0xC11B, round_]),
                       budget=cfg.climb_evaluations, spent=lambda: self.count,
                       default_subtree=self.default_subtree,
                       min_subtrees=2 if self.base_grammar.structured_rules else 1,
                       batch=cfg.batch_size,
                       regrowth=regrow_move(self.base_grammar, self.default_subtree,
                                            self.rollout) if cfg.climb_regrow else None,
                       regrow=cfg.climb_regrow,
                       edits=partial(node_edits, self.base_grammar) if cfg.climb_regrow
                       else None, b_prime=self.b_prime)
        if result.local_optimum:
            self._optima.add(result.best_tree)
        if result.best_reward > round_best[1]:
            return result.best_tree, result.best_reward
        return round_best

    def _search(self, grammar: Grammar, rng: np.random.Generator) -> DagSearch:
        cfg = self.config
        return DagSearch(grammar, rng, uct_c=cfg.uct_constant, selection=cfg.selection,
                         transpositions=self.settings.search == "mcdags",
                         backward_depth=cfg.backward_depth, backward_max=cfg.backward_max,
                         backprop=cfg.backprop, rollout=self.rollout,
                         default_subtree=str(self.default_subtree) if self.default_subtree
                         else None, reference=self.reference, reconstruct=self._reconstruct)

    def _anneal(self, shortcuts: list[Tree],
                rng: np.random.Generator) -> tuple[str | None, float]:
        """SA from the best tree so far, or with ``sa_start: since_reset`` (and restarts) the
        best since the last reset (its b'); returns its result if it improved on it."""
        cfg = self.config
        since_reset = cfg.sa_start == "since_reset" and self.settings.restarts
        begin = self.retained.epoch_best[0] if since_reset else self.best_tree
        if begin is None:
            return None, -math.inf
        start = self.evaluator.cache[begin]
        subs = state_of(self.b_prime(start), self.default_subtree)
        if not subs:
            return None, -math.inf
        result = anneal(subs, start.reward, shortcuts, self.evaluate, rng,
                        iterations=cfg.sa_iterations,
                        initial_temperature=cfg.sa_initial_temperature,
                        patience=cfg.sa_patience, default_subtree=self.default_subtree,
                        batch=cfg.batch_size,
                        min_subtrees=2 if self.base_grammar.structured_rules else 1,
                        scale=cfg.sa_scale,
                        moves=sa_moves(self.base_grammar, self.default_subtree, self.rollout,
                                       cfg.regrow_weight, cfg.sa_inner_moves))
        if result.best_reward > start.reward:
            return result.best_tree, result.best_reward
        return None, -math.inf
