"""The retained set of shortcut subtrees between the learner's rounds (the paper's
"shortcuts ∪ new_shortcuts", Alg. 1 line 8), and the epochs a reset ends.

The rules (the reasons for each: the notes in docs/design.md):

- candidates are the round's shortcuts (:meth:`DagSearch.shortcuts`) and the level-1
  subtrees of the best tree found since the last reset (an SA round contributes through
  them when it improves the best tree);
- subtrees the learner does not keep (``keeps``: the default subtree, and subtrees without
  an action such as b' leftovers ``-> ( (0) )``) are dropped;
- at most ``max_shortcuts`` are kept, ranked by the reward of the tree they came from (then
  by recency);
- after ``shortcut_reset`` rounds without a better tree than the best since the last reset,
  the set is cleared and that best is forgotten (not the global best, which the learner
  keeps and returns), so the next rounds restart from the grammar alone.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Iterable

from bt_search.tree.model import Tree

log = logging.getLogger(__name__)


class RetainedSet:
    """The retained subtrees (:attr:`subtrees`, in the order they came) and the best tree
    since the last reset (:attr:`epoch_best`: tree text and reward, ``(None, -inf)`` after
    a reset)."""

    def __init__(self, max_shortcuts: int, shortcut_reset: int,
                 keeps: Callable[[Tree], bool]):
        self.max_shortcuts = max_shortcuts
        self.shortcut_reset = shortcut_reset
        self.keeps = keeps
        self.subtrees: list[Tree] = []
        self.epoch_best: tuple[str | None, float] = (None, -math.inf)
        self._source: dict[Tree, tuple[float, int]] = {}  # subtree -> (reward, round)
        self._stale = 0

    def update(self, found: Iterable[tuple[Tree, float]],
               round_best: tuple[str | None, float], round_: int,
               subtrees_of: Callable[[str], Iterable[Tree]]) -> bool:
        """After round ``round_``, whose best was ``round_best`` and whose shortcuts (with
        the rewards of their trees) ``found``: the rules of the module docstring.
        ``subtrees_of(tree)`` gives the level-1 subtrees of a tree the round's evaluation
        knows (its b'). Returns whether the set was cleared."""
        tree, f = round_best
        if tree is not None and f > self.epoch_best[1]:
            self.epoch_best, self._stale = (tree, f), 0
        else:
            self._stale += 1
        if self.shortcut_reset and self._stale >= self.shortcut_reset:
            log.debug("round %d: %d rounds without progress, clearing %d shortcuts", round_,
                      self._stale, len(self.subtrees))
            self.subtrees.clear()
            self._source.clear()
            self.epoch_best, self._stale = (None, -math.inf), 0
            return True
        candidates = list(found)
        best_tree, best_f = self.epoch_best
        if best_tree is not None:
            candidates += [(z, best_f) for z in subtrees_of(best_tree)]
        for z, reward in candidates:
            if not self.keeps(z):
                continue
            prev = self._source.get(z)
            self._source[z] = (reward if prev is None else max(reward, prev[0]), round_)
            if z not in self.subtrees:
                self.subtrees.append(z)
        if self.max_shortcuts and len(self.subtrees) > self.max_shortcuts:
            ranked = sorted(self.subtrees,
                            key=lambda z: (-self._source[z][0], -self._source[z][1]))
            keep = set(ranked[:self.max_shortcuts])
            self.subtrees[:] = [z for z in self.subtrees if z in keep]
        return False
