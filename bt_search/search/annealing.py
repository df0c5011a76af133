"""Simulated annealing over ordered lists of level-1 subtrees (the paper's Sec. IV-C).

The state is the list of level-1 subtrees of a tree (the default subtree, when there is one,
stays fixed at the right end). It starts from the given state; each iteration proposes a
neighbour by one of the moves (swap two, remove one, insert a retained shortcut; a move that
does not apply is redrawn; no neighbour has fewer than ``min_subtrees`` subtrees), accepts
it if at least as good, else with probability ``exp((f' - f) / (T * scale))`` (``scale``:
by :data:`SCALES`, the magnitude of the best reward so far, or the spread of the rewards
the run has seen), cools ``T`` by the schedule, and returns to the
best state after ``patience`` iterations without a new best. It never returns a tree worse
than its start. Moves and the schedule are plain callables. The choices where the paper
leaves room, and why: docs/design.md.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from bt_search.search.types import EvaluateBatch
from bt_search.tree.model import Tree, join_subtrees, parse, split_subtrees

Schedule = Callable[[int, int, float], float]
"""``schedule(iteration, iterations, initial_temperature) -> temperature``."""
Move = Callable[[list[Tree], Sequence[Tree], np.random.Generator], list[Tree] | None]
"""``move(state, pool, rng)`` -> a neighbour state, or None when the move does not apply."""


def state_of(tree_text: str, default_subtree: Tree | None) -> list[Tree]:
    """The state of a tree: its level-1 subtrees without the default subtree at the end."""
    subs = list(split_subtrees(parse(tree_text)))
    if default_subtree is not None and subs and subs[-1] == default_subtree:
        subs.pop()
    return subs


def state_text(state: Sequence[Tree], default_subtree: Tree | None) -> str:
    """The tree text of a state (inverse of :func:`state_of`)."""
    subs = list(state) + ([default_subtree] if default_subtree is not None else [])
    return str(join_subtrees(subs))


def linear_cooling(k: int, iterations: int, t0: float) -> float:
    return t0 * (1.0 - k / iterations)


def swap_two(state: list[Tree], pool: Sequence[Tree],
             rng: np.random.Generator) -> list[Tree] | None:
    if len(state) < 2:
        return None
    i, j = (int(x) for x in rng.choice(len(state), size=2, replace=False))
    out = list(state)
    out[i], out[j] = out[j], out[i]
    return out


def remove_one(state: list[Tree], pool: Sequence[Tree],
               rng: np.random.Generator) -> list[Tree] | None:
    if len(state) < 2:
        return None
    out = list(state)
    del out[int(rng.integers(len(out)))]
    return out


def insert_one(state: list[Tree], pool: Sequence[Tree],
               rng: np.random.Generator) -> list[Tree] | None:
    present = set(state)
    choices = [t for t in pool if t not in present]
    if not choices:
        return None
    out = list(state)
    out.insert(int(rng.integers(len(out) + 1)), choices[int(rng.integers(len(choices)))])
    return out


MOVES: tuple[Move, ...] = (swap_two, remove_one, insert_one)

SCALES = ("magnitude", "spread")
"""What the temperature is relative to: ``magnitude``, |f*| (the best reward so far: the
paper's rewards are counts > 0); ``spread``, the interquartile range of the rewards of the
neighbours evaluated so far (|f*| until there are :data:`SPREAD_MIN` of them), which does not
vanish near an optimum of 0 or blow up with a large cost."""
SPREAD_MIN = 4


def temperature_scale(rule: str, best: float, seen: Sequence[float]) -> float:
    """The reward scale the temperature is relative to, by rule (:data:`SCALES`)."""
    if rule == "spread" and len(seen) >= SPREAD_MIN:
        q1, q3 = np.percentile(seen, [25.0, 75.0])
        return max(float(q3 - q1), 1e-9)
    return max(abs(best), 1e-9)


@dataclass(frozen=True)
class AnnealingResult:
    best_tree: str | None
    best_reward: float
    iterations: int


def anneal(
    initial: Sequence[Tree],
    initial_reward: float,
    pool: Sequence[Tree],
    evaluate: EvaluateBatch,
    rng: np.random.Generator,
    *,
    iterations: int = 1000,
    initial_temperature: float = 0.1,
    patience: int = 100,
    default_subtree: Tree | None = None,
    schedule: Schedule = linear_cooling,
    moves: Sequence[Move] = MOVES,
    batch: int = 1,
    min_subtrees: int = 1,
    scale: str = "magnitude",
) -> AnnealingResult:
    """Anneal from ``initial`` (level-1 subtrees without the default one). Neighbours with
    fewer than ``min_subtrees`` subtrees are not proposed (the structured grammar derives
    at least two besides the default).

    With ``batch > 1`` several neighbours of the current state are proposed and evaluated
    together, then considered in order (each against the state as it then is), which keeps
    several evaluations in flight; ``batch=1`` is the classic serial algorithm.
    """

    def tree_of(state: Sequence[Tree]) -> str:
        return state_text(state, default_subtree)

    current = list(initial)
    current_f = initial_reward
    seen: list[float] = []
    best, best_f = list(current), current_f
    stale = 0
    k = 0
    while k < iterations:
        proposals: list[list[Tree]] = []
        for _ in range(min(batch, iterations - k)):
            cand = None
            for _attempt in range(8):
                move = moves[int(rng.integers(len(moves)))]
                cand = move(current, pool, rng)
                if cand is not None and len(cand) >= min_subtrees:
                    break
                cand = None
            if cand is None:
                return AnnealingResult(tree_of(best), best_f, k)
            proposals.append(cand)
        results = evaluate([tree_of(c) for c in proposals])
        for cand, ev in zip(proposals, results, strict=False):
            temperature = schedule(k, iterations, initial_temperature)
            k += 1
            f = ev.reward
            if scale == "spread":
                seen.append(f)
            if f >= current_f:
                accept = True
            elif temperature <= 0:
                accept = False
            else:
                size = temperature_scale(scale, best_f, seen)
                accept = bool(rng.random() < math.exp((f - current_f) / (temperature * size)))
            if accept:
                current, current_f = cand, f
            if f > best_f:
                best, best_f, stale = list(cand), f, 0
            else:
                stale += 1
                if stale >= patience:
                    current, current_f, stale = list(best), best_f, 0
        if len(results) < len(proposals):
            break
    return AnnealingResult(tree_of(best), best_f, k)
