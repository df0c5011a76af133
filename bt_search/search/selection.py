"""The final choice among a run's best trees, made on validation worlds.

When ``learning.validation_episodes`` is set (why: docs/design.md), the
``validation_candidates`` distinct trees with the highest training reward (with rotating
training worlds: the latest round bests and incumbents,
:meth:`~bt_search.search.worlds.TrainingWorlds.shortlist`) are re-scored on
that many validation worlds, disjoint from the training worlds and from the held-out worlds
used for reports (seeds in [10^9, 2*10^9), which held-out seeds such as 100000.. never
reach), and the one with the best validation mean is the run's answer. Its training reward,
validation reward and the search's raw best are all reported
(:func:`bt_search.search.summary.summarise_run`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any

import numpy as np

from bt_search.evaluation.evaluator import Evaluation, Evaluator


def validation_seeds(run_seed: int, count: int, avoid: Iterable[int]) -> tuple[int, ...]:
    """``count`` world seeds for validation, none of them in ``avoid`` (the training seeds)."""
    taken = set(avoid)
    rng = np.random.default_rng(np.random.SeedSequence([run_seed, 0x7A11D]))
    out: list[int] = []
    while len(out) < count:
        s = int(rng.integers(10**9, 2 * 10**9))
        if s not in taken:
            taken.add(s)
            out.append(s)
    return tuple(out)


def top_by_reward(cache: Mapping[str, Evaluation], n: int) -> list[Evaluation]:
    """The ``n`` evaluations of ``cache`` with the highest reward (failures left out; ties
    by tree text): the final choice's candidates on one set of training worlds."""
    return sorted((ev for ev in cache.values() if not ev.failed),
                  key=lambda ev: (-ev.reward, ev.tree))[:n]


@dataclass(frozen=True)
class Selection:
    """The chosen ``tree`` with its training and validation rewards, every candidate scored,
    and the reference tree's validation reward when one was given."""

    tree: str
    training_reward: float
    validation_reward: float
    candidates: tuple[tuple[str, float, float], ...]  # (tree, training, validation)
    reference_reward: float | None = None  # the reference tree's validation reward


def select(cache: Mapping[str, Evaluation], task_id: str, task_params: Mapping[str, Any],
           run_seed: int, training: Iterable[int], episodes: int, candidates: int,
           executor: Executor | None = None, runtime: str = "fast",
           reference: str | None = None,
           shortlist: Sequence[Evaluation] | None = None) -> Selection | None:
    """Re-score the top ``candidates`` trees of ``cache`` (or the given ``shortlist``) on
    validation worlds, and the ``reference`` tree (a manual design) on the same worlds if
    one is given."""
    ranked = list(shortlist) if shortlist is not None else top_by_reward(cache, candidates)
    if not ranked:
        return None
    seeds = validation_seeds(run_seed, episodes, training)
    scorer = Evaluator(task_id, task_params, seeds, executor, runtime)
    texts = [ev.tree for ev in ranked]
    scored = scorer.evaluate_many(texts if reference is None else [*texts, reference])
    rows = tuple((ev.tree, ev.reward, val.reward)
                 for ev, val in zip(ranked, scored[:len(ranked)], strict=True))
    best = max(rows, key=lambda r: (r[2], r[1]))
    return Selection(best[0], best[1], best[2], rows,
                     None if reference is None else scored[-1].reward)
