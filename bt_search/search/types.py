"""Types shared by the searches (MCDAGS/MCTS, random search, SA, hill climbing)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from bt_search.evaluation.evaluator import Evaluation
from bt_search.tree.model import Tree

EvaluateBatch = Callable[[Sequence[str]], list[Evaluation]]
"""Evaluates tree texts in order; returns fewer results than asked when the budget ran out."""


@dataclass(frozen=True)
class SearchResult:
    """What one round of a derivation search found: the best tree and its reward, the
    shortcut subtrees it proposes (with the reward of the tree each was split from) and how
    many samples it spent."""

    best_tree: str | None
    best_reward: float
    shortcuts: tuple[Tree, ...]
    samples: int
    shortcut_rewards: tuple[float, ...] = ()
    """For each shortcut, the reward of the tree it was split from."""


@dataclass(frozen=True)
class LearnResult:
    """What a learner run (Algorithm 1) ended with."""

    best_tree: str | None
    best_reward: float
    evaluations: int
    rounds: int
    stopped: str  # "rounds", "budget", "time", "target" or "interrupted"
    shortcuts: tuple[str, ...]
