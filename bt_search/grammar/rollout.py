"""Rollouts: random left-most completion of a partial derivation (the MCDAGS simulation step).

:class:`RolloutPolicy` says how productions are drawn (:func:`choose`); :func:`complete`
derives a terminal word with it. :class:`Completer` is the fast path of
:func:`complete_slow`: it keeps each level-1 subtree's needs and used leaves incrementally
instead of rescanning the word at every step, and matches the reference draw for draw (a
property test checks it). Both apply the grammar's own context and length rules
(:meth:`Grammar.fits`, :meth:`Grammar.within_length`), so no rollout dead-ends.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bt_search.errors import GrammarError
from bt_search.grammar.core import Grammar
from bt_search.grammar.resources import Counts, add
from bt_search.grammar.words import (
    LEVEL1,
    Production,
    Word,
    in_subtree_context,
    root_items,
    subtree_span,
)
from bt_search.tree.model import Tree


@dataclass(frozen=True)
class RolloutPolicy:
    """How a rollout draws productions (see :func:`choose`) and, with ``incumbent_weight``,
    how often it ends the root's list with the incumbent's remaining subtrees (see
    :class:`Completer`)."""

    shortcut_weight: float = 0.5
    length_bias: float = 0.0
    guarded_weight: float = 0.0
    incumbent_weight: float = 0.0


DEFAULT_ROLLOUT = RolloutPolicy()


def choose(grammar: Grammar, options: Sequence[Production], rng: np.random.Generator,
           policy: RolloutPolicy = DEFAULT_ROLLOUT) -> Production:
    """The rollout policy: one of ``options`` (applicable productions of ``grammar``, not
    empty). When shortcuts compete with ordinary productions, a shortcut is taken with
    probability ``policy.shortcut_weight`` (uniform among shortcuts). A fresh level-1
    subtree starts with conditions (a guarded rule, ``-> ( l1 ... )``) with probability
    ``policy.guarded_weight`` when that is > 0 and the group offers both kinds. Otherwise
    production p is drawn with weight ``exp(-length_bias * d(p))``, d(p) being
    :attr:`Grammar.length_deltas`: ``length_bias = 0`` is uniform; larger values favour
    small trees (parsimony) by making recursion stop sooner. Why: docs/design.md."""
    if len(options) == 1:
        return options[0]
    shortcuts = [p for p in options if p.shortcut]
    if shortcuts and len(shortcuts) < len(options):
        if rng.random() < policy.shortcut_weight:
            return shortcuts[int(rng.integers(len(shortcuts)))]
        options = [p for p in options if not p.shortcut]
        if len(options) == 1:
            return options[0]
    if policy.guarded_weight > 0.0 and options[0].lhs.startswith("<sg|"):
        guarded = [p for p in options if p.rhs[2].startswith("<l1|")]
        if guarded and len(guarded) < len(options):
            if rng.random() < policy.guarded_weight:
                options = guarded
            else:
                options = [p for p in options if not p.rhs[2].startswith("<l1|")]
            if len(options) == 1:
                return options[0]
    if policy.length_bias == 0.0:
        return options[int(rng.integers(len(options)))]
    delta = grammar.length_deltas
    low = min(delta[p.index] for p in options)
    weights = [math.exp(-policy.length_bias * (delta[p.index] - low)) for p in options]
    x = rng.random() * sum(weights)
    for p, w in zip(options, weights, strict=True):
        x -= w
        if x < 0:
            return p
    return options[-1]


def complete(grammar: Grammar, word: Word, rng: np.random.Generator,
             policy: RolloutPolicy = DEFAULT_ROLLOUT, incumbent: Sequence[str] = ()) -> Word:
    """Derive a terminal word from ``word``: repeatedly expand the left-most non-terminal
    with a production drawn by :func:`choose` (the rollout); ``incumbent`` (shortcut
    symbols) may complete the root's list, see :class:`Completer`. Without an incumbent
    this matches :func:`complete_slow` draw for draw."""
    return Completer(grammar, rng, policy, incumbent).run(word)


def complete_slow(grammar: Grammar, word: Word, rng: np.random.Generator,
                  policy: RolloutPolicy = DEFAULT_ROLLOUT) -> Word:
    """Reference implementation of :func:`complete` on whole words."""
    while True:
        i = next((k for k, s in enumerate(word) if s[0] == "<"), -1)
        if i < 0:
            return word
        options = grammar.productions_at(word, i)
        if not options:
            raise GrammarError(f"dead end at {word[i]} in {' '.join(word)}")
        word = grammar.apply(word, i, choose(grammar, options, rng, policy))


def random_word(grammar: Grammar, rng: np.random.Generator,
                policy: RolloutPolicy = DEFAULT_ROLLOUT) -> Word:
    """A random terminal word of ``grammar`` (a rollout from the start symbol)."""
    return complete(grammar, grammar.start, rng, policy)


def random_tree(grammar: Grammar, rng: np.random.Generator,
                policy: RolloutPolicy = DEFAULT_ROLLOUT) -> Tree:
    """The tree of :func:`random_word`."""
    return grammar.to_tree(random_word(grammar, rng, policy))


@dataclass(slots=True)
class SubtreeState:
    """What a rollout knows of one level-1 subtree while deriving it: its needs and the
    leaves it holds (shared by every pending symbol of that subtree)."""

    counts: Counts
    used: set[str]


class Completer:
    """Left-most completion with per-subtree state kept incrementally (no word rescans).

    ``incumbent`` (shortcut symbols of the grammar, in order) makes the rollout valued in
    context: when the root's remaining list ``<s+>`` comes up, with probability
    ``policy.incumbent_weight`` it derives the incumbent's subtrees that the root's list
    does not hold yet (through their ``s -> z`` productions, so the rollout is still a
    derivation of the word) instead of random subtrees. A fresh subtree left of ``<s+>`` is
    then scored as an insertion into the best tree known rather than next to random ones.
    """

    def __init__(self, grammar: Grammar, rng: np.random.Generator, policy: RolloutPolicy,
                 incumbent: Sequence[str] = ()):
        self.g = grammar
        self.rng = rng
        self.policy = policy
        self.incumbent = incumbent

    def run(self, word: Word) -> Word:
        """A terminal word derived from ``word`` (``word`` itself if it is terminal)."""
        g = self.g
        if g.is_terminal(word):
            return word
        total = g.min_length(word)
        out: list[str] = []
        stack: list[tuple[str, SubtreeState | None]] = []
        spans = self._initial_spans(word)
        for k in range(len(word) - 1, -1, -1):
            stack.append((word[k], spans[k]))
        resource_deltas, length_deltas = g.resource_deltas, g.length_deltas
        while stack:
            sym, span = stack.pop()
            if sym[0] != "<":
                out.append(sym)
                continue
            if (sym == "<s+>" and self.incumbent and self.policy.incumbent_weight > 0.0
                    and self.rng.random() < self.policy.incumbent_weight):
                present = set(root_items(out))
                rest = [z for z in self.incumbent if z not in present]
                if rest:
                    out.extend(rest)
                    continue
            options = g.productions_for(sym)
            if span is not None:
                ok = [p for p in options if g.fits(p, span.counts, span.used)]
            else:
                ok = list(options)
            short = g.within_length(ok, total)
            if not short:
                raise GrammarError(f"dead end at {sym}")
            p = choose(g, short, self.rng, self.policy)
            total += length_deltas[p.index]
            if sym in LEVEL1:
                children = [(s, self._fresh(s)) for s in p.rhs]
            else:
                if span is not None:
                    span.counts = add(span.counts, resource_deltas[p.index])
                    if p.leaf is not None:
                        span.used.add(p.leaf)
                children = [(s, span) for s in p.rhs]
            stack.extend(reversed(children))
        return tuple(out)

    def _fresh(self, symbol: str) -> SubtreeState | None:
        if not (self.g.structured_rules and in_subtree_context(symbol)):
            return None
        return SubtreeState(self.g.symbol_counts(symbol), set())

    def _initial_spans(self, word: Word) -> list[SubtreeState | None]:
        g = self.g
        spans: list[SubtreeState | None] = [None] * len(word)
        if not g.structured_rules:
            return spans
        cache: dict[tuple[int, int], SubtreeState] = {}
        for k, s in enumerate(word):
            if not in_subtree_context(s):
                continue
            bounds = subtree_span(word, k)
            if bounds not in cache:
                start, end = bounds
                used = {t for t in word[start:end] if t[0] in "[(" and len(t) > 1}
                cache[bounds] = SubtreeState(g.span_counts(word, start, end), used)
            spans[k] = cache[bounds]
        return spans
