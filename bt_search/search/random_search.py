"""Random search, the floor: evaluate random derivations of the grammar."""

from __future__ import annotations

import math

import numpy as np

from bt_search.evaluation.evaluator import Evaluation
from bt_search.grammar.core import Grammar
from bt_search.grammar.rollout import DEFAULT_ROLLOUT, RolloutPolicy, random_word
from bt_search.search.batches import run_batches
from bt_search.search.types import EvaluateBatch, SearchResult


def random_search(grammar: Grammar, rng: np.random.Generator, samples: int,
                  evaluate: EvaluateBatch, batch: int = 1,
                  rollout: RolloutPolicy = DEFAULT_ROLLOUT) -> SearchResult:
    """Evaluate up to ``samples`` random derivations of ``grammar`` drawn with ``rollout``,
    ``batch`` at a time; the result holds the best (no shortcuts)."""
    best_tree: str | None = None
    best_reward = -math.inf

    def propose(k: int) -> list[str]:
        return [grammar.to_text(random_word(grammar, rng, rollout)) for _ in range(k)]

    def update(_: str, ev: Evaluation) -> None:
        nonlocal best_tree, best_reward
        if ev.reward > best_reward:
            best_tree, best_reward = ev.tree, ev.reward

    done = run_batches(samples, batch, propose, lambda text: text, evaluate, update)
    return SearchResult(best_tree, best_reward, (), done)
