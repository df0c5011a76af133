"""Rollouts: random left-most completion of a partial derivation (the MCDAGS simulation step).

:class:`RolloutPolicy` says how productions are drawn (see ``Grammar.choose``);
:class:`Completer` is the fast path of ``Grammar.complete_slow``: it keeps each level-1
subtree's resource counts and used leaves incrementally instead of rescanning the word at
every step, and matches the reference draw for draw (a property test checks it).
:func:`feasible` is the resource check both use: can a partial subtree still be finished
with its group's distinct actions and conditions, so that no rollout dead-ends.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from bt_search.errors import GrammarError

if TYPE_CHECKING:
    from bt_search.grammar.core import Grammar, Word

LEVEL1 = frozenset({"<S>", "<s>", "<s+>"})
"""Non-terminals whose right-hand sides start separate level-1 subtrees."""


@dataclass(frozen=True)
class RolloutPolicy:
    """How a rollout draws productions (see :meth:`Grammar.choose`) and, with
    ``incumbent_weight``, how often it ends the root's list with the incumbent's remaining
    subtrees (see :class:`Completer`)."""

    shortcut_weight: float = 0.5
    length_bias: float = 0.0
    guarded_weight: float = 0.0
    incumbent_weight: float = 0.0


DEFAULT_ROLLOUT = RolloutPolicy()


def feasible(a: int, c: int, f: int, ell: int, n_a: int, n_c: int) -> bool:
    """Can a subtree needing ``a`` actions, ``c`` conditions, ``f`` fallbacks (each: 2 actions,
    or 1 action and 1 condition) and ``ell`` l1 symbols (each: 1 condition, or 2 actions) be
    finished with ``n_a`` distinct actions and ``n_c`` distinct conditions?"""
    spare = n_c - c
    if spare < 0:
        return False
    y = ell if ell < spare else spare
    x = min(f, spare - y)
    return a + 2 * f - x + 2 * (ell - y) <= n_a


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
        g = self.g
        if g.is_terminal(word):
            return word
        total = g.min_length(word)
        out: list[str] = []
        # stack of (symbol, span state); a span state is [a, c, f, l1, used names]
        stack: list[tuple[str, list[object] | None]] = []
        spans = self._initial_spans(word)
        for k in range(len(word) - 1, -1, -1):
            stack.append((word[k], spans[k]))
        by_lhs, delta, len_delta = g._by_lhs, g._delta, g._len_delta
        capacity, limit = g._capacity, g.max_length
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
            options = by_lhs[sym]
            if span is not None:
                a, c, f, ell, used = span
                ok = []
                for p in options:
                    if p.leaf is not None and p.leaf in used:  # type: ignore[operator]
                        continue
                    da, dc, df, dl = delta[p.index]
                    n_a, n_c = capacity[p.group]
                    if feasible(a + da, c + dc, f + df, ell + dl, n_a, n_c):  # type: ignore[operator]
                        ok.append(p)
            else:
                ok = list(options)
            short = [p for p in ok if total + len_delta[p.index] <= limit]
            if not short and ok:
                best = min(len_delta[p.index] for p in ok)
                short = [p for p in ok if len_delta[p.index] == best]
            if not short:
                raise GrammarError(f"dead end at {sym}")
            p = g.choose(short, self.rng, self.policy)
            total += len_delta[p.index]
            if sym in LEVEL1:
                children = [(s, self._fresh(s)) for s in p.rhs]
            else:
                if span is not None:
                    da, dc, df, dl = delta[p.index]
                    span[0] += da  # type: ignore[operator]
                    span[1] += dc  # type: ignore[operator]
                    span[2] += df  # type: ignore[operator]
                    span[3] += dl  # type: ignore[operator]
                    if p.leaf is not None:
                        span[4].add(p.leaf)  # type: ignore[attr-defined]
                children = [(s, span) for s in p.rhs]
            stack.extend(reversed(children))
        return tuple(out)

    def _fresh(self, symbol: str) -> list[object] | None:
        if symbol[0] != "<" or symbol in LEVEL1 or symbol == "<A*>" or not self.g.structured_rules:
            return None
        return [*self.g._symbol_counts(symbol), set()]

    def _initial_spans(self, word: Word) -> list[list[object] | None]:
        g = self.g
        spans: list[list[object] | None] = [None] * len(word)
        if not g.structured_rules:
            return spans
        cache: dict[tuple[int, int], list[object]] = {}
        for k, s in enumerate(word):
            if s[0] != "<" or s in LEVEL1 or s == "<A*>":
                continue
            bounds = g._span(word, k)
            if bounds not in cache:
                start, end = bounds
                used = {t for t in word[start:end] if t[0] in "[(" and len(t) > 1}
                cache[bounds] = [*g._span_counts(word, start, end), used]
            spans[k] = cache[bounds]
        return spans


def root_items(out: Sequence[str]) -> list[str]:
    """The complete level-1 items of a left-most partial word ``? ( item item ...`` as
    shortcut symbols (a derived item is written as the shortcut of its text)."""
    from bt_search.grammar.core import leading_items  # grammar imports this module

    return [z if z[0] == "{" else "{" + z + "}" for z in leading_items(out)]
