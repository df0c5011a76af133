"""Genetic-programming operators that keep the grammar's structure (``gp-structured``).

An individual is a tree the grammar derives; the operators act on its list of level-1
subtrees, the default subtree (when the grammar has one) staying fixed at the right end, as
in simulated annealing. Every level-1 subtree comes from a rollout of the grammar, so each
holds one group's leaves, conditions left of actions, each leaf at most once; any list of
at least ``min_subtrees`` of them is a word of the grammar again. Operators:

- **initial**: a random derivation of the grammar (a rollout);
- **crossover**: exchange one level-1 subtree between the parents (sizes add up);
- **mutation add**: insert a fresh subtree (a random level-1 subtree of a new rollout) at a
  random place; **delete**: remove one (never below ``min_subtrees``); **replace**: one
  subtree by a fresh one.

Children longer than the grammar's ``max_length`` symbols are refused.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from bt_search.grammar.core import Grammar
from bt_search.grammar.rollout import RolloutPolicy, random_word
from bt_search.search.gp import Operators
from bt_search.search.gp_operators import ATTEMPTS, symbols
from bt_search.tree.model import Tree, action, join_subtrees, sequence, split_subtrees


class StructuredOperators:
    """The operators over level-1 subtree lists of ``grammar`` (module docstring)."""

    def __init__(self, grammar: Grammar, rollout: RolloutPolicy, p_add: float,
                 p_delete: float):
        self.grammar = grammar
        self.rollout = rollout
        self.p_add = p_add
        self.p_delete = p_delete
        default = grammar.default_action
        self.default: Tree | None = sequence(action(default)) if default else None
        self.min_subtrees = 2 if grammar.structured_rules else 1

    def operators(self) -> Operators:
        return Operators(self.initial, self.crossover, self.mutate)

    # --- states: the level-1 subtrees without the default -------------------------------
    def state(self, tree: Tree) -> list[Tree]:
        subs = list(split_subtrees(tree))
        if self.default is not None and subs and subs[-1] == self.default:
            subs.pop()
        return subs

    def tree(self, state: Sequence[Tree]) -> Tree | None:
        """The tree of ``state``, or ``None`` if it is too short or too long."""
        if len(state) < self.min_subtrees:
            return None
        tail = [self.default] if self.default is not None else []
        tree = join_subtrees([*state, *tail])
        return tree if symbols(tree) <= self.grammar.max_length else None

    def initial(self, rng: np.random.Generator) -> Tree:
        return self.grammar.to_tree(random_word(self.grammar, rng, self.rollout))

    def fresh(self, rng: np.random.Generator) -> Tree:
        """A random level-1 subtree of a new rollout."""
        subs = self.state(self.initial(rng))
        return subs[int(rng.integers(len(subs)))]

    # --- operators -----------------------------------------------------------------------
    def crossover(self, a: Tree, b: Tree,
                  rng: np.random.Generator) -> tuple[Tree, Tree] | None:
        sa, sb = self.state(a), self.state(b)
        for _ in range(ATTEMPTS):
            i, j = int(rng.integers(len(sa))), int(rng.integers(len(sb)))
            ca = self.tree([*sa[:i], sb[j], *sa[i + 1:]])
            cb = self.tree([*sb[:j], sa[i], *sb[j + 1:]])
            if ca is not None and cb is not None:
                return ca, cb
        return None

    def mutate(self, tree: Tree, rng: np.random.Generator) -> Tree | None:
        s = self.state(tree)
        for _ in range(ATTEMPTS):
            r = rng.random()
            if r < self.p_delete:
                k = int(rng.integers(len(s)))
                new = [*s[:k], *s[k + 1:]]
            elif r < self.p_delete + self.p_add:
                k = int(rng.integers(len(s) + 1))
                new = [*s[:k], self.fresh(rng), *s[k:]]
            else:
                k = int(rng.integers(len(s)))
                new = [*s[:k], self.fresh(rng), *s[k + 1:]]
            child = self.tree(new)
            if child is not None and child != tree:
                return child
        return None
