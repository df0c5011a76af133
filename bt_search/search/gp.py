"""Genetic programming over behavior trees: the generational loop (methods ``gp``,
``gp-structured``).

One generation, from a population of distinct trees with their fitness:

1. **crossover**: ``round(crossover * population)`` parents (rounded down to even) are
   chosen by :func:`knockout_tournament`; ``crossover_offspring`` times over, they are paired
   at random without repetition and each pair gives two children;
2. **mutation**: as many of the other individuals as ``(1 - crossover) * population`` are
   chosen by the same tournament, and each gives ``mutation_offspring`` mutated children;
3. every child differs from every individual of the population and from the other children
   (canonical text): a child that does not is redrawn (at most ``ATTEMPTS`` times);
4. the children are evaluated, in order, through the caller's :data:`EvaluateBatch` (so the
   cache, the budget and the progress log are the caller's);
5. **survivors**: of the parents and children, the ``round(elite_fraction * population)``
   fittest survive, the rest of the new population is chosen by the tournament.

The first generation is ``population`` distinct random trees. The search is deterministic
given its generator and the evaluation results.

When the caller's evaluation changes (the learner's rotating training worlds), the fitness
values kept across generations no longer compare with new ones: :meth:`GeneticSearch.rescore`
re-evaluates the population and replaces them, so selection always compares fitness from
one evaluation.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from bt_search.evaluation.evaluator import Evaluation
from bt_search.search.gp_operators import ATTEMPTS
from bt_search.search.types import EvaluateBatch, SearchResult
from bt_search.tree.model import Tree


@dataclass(frozen=True)
class GpParameters:
    """The GP settings (the learning keys ``gp_*``)."""

    population: int = 30
    elite_fraction: float = 0.1
    crossover: float = 0.4
    mutation_add: float = 0.5
    mutation_delete: float = 0.2
    initial_length: int = 4
    crossover_offspring: int = 2
    mutation_offspring: int = 4


@dataclass(frozen=True)
class Operators:
    """What the loop varies: a random ``initial`` individual, ``crossover`` of two parents
    into two children and ``mutate``; each returns ``None`` when it found no valid tree."""

    initial: Callable[[np.random.Generator], Tree]
    crossover: Callable[[Tree, Tree, np.random.Generator], tuple[Tree, Tree] | None]
    mutate: Callable[[Tree, np.random.Generator], Tree | None]


def knockout_tournament(fitness: Sequence[float], n_winners: int,
                        rng: np.random.Generator) -> list[int]:
    """``n_winners`` distinct indices of ``fitness`` chosen by a knockout bracket: shuffled,
    padded with byes to ``n_winners * 2**k`` entrants, then adjacent pairs play (the fitter
    wins, the one drawn first on a tie) until ``n_winners`` remain. All when ``n_winners``
    is at least their number."""
    order = [int(i) for i in rng.permutation(len(fitness))]
    if n_winners >= len(order):
        return order
    if n_winners <= 0:
        return []
    size = n_winners
    while size < len(order):
        size *= 2
    entrants: list[int | None] = []
    byes = size - len(order)
    for k, i in enumerate(order):  # byes go first in a pair, so they never meet each other
        if k < byes:
            entrants.append(None)
        entrants.append(i)
    while len(entrants) > n_winners:
        entrants = [_match(a, b, fitness) for a, b in zip(entrants[::2], entrants[1::2],
                                                             strict=True)]
    return [i for i in entrants if i is not None]


def _match(a: int | None, b: int | None, fitness: Sequence[float]) -> int | None:
    if a is None:
        return b
    if b is None:
        return a
    return b if fitness[a] < fitness[b] else a


def elites(fitness: Sequence[float], n: int) -> list[int]:
    """The indices of the ``n`` fittest (ties: the earlier first)."""
    return sorted(range(len(fitness)), key=lambda i: (-fitness[i], i))[:max(n, 0)]


class GeneticSearch:
    """A GP population that lives across calls of :meth:`run` (the learner's rounds)."""

    def __init__(self, operators: Operators, params: GpParameters, rng: np.random.Generator):
        self.ops = operators
        self.params = params
        self.rng = rng
        self.population: list[Tree] = []
        self.fitness: list[float] = []
        self.generation = 0
        self.best_tree: str | None = None
        self.best_reward = -math.inf

    def run(self, samples: int, evaluate: EvaluateBatch, batch: int = 1) -> SearchResult:
        """Whole generations until at least ``samples`` children were evaluated (cache hits
        included) or ``evaluate`` ran out of budget; the result holds the best so far."""
        spent = 0
        while spent < samples:
            asked, got = self.step(evaluate, batch)
            spent += got
            if got < asked or asked == 0:
                break
        return SearchResult(self.best_tree, self.best_reward, (), spent)

    def step(self, evaluate: EvaluateBatch, batch: int) -> tuple[int, int]:
        """One generation (the first: the initial population). Returns how many trees it
        asked to evaluate and how many were evaluated."""
        if not self.population:
            children = self._initial()
            results = self._evaluate(children, evaluate, batch)
            self.population = children[:len(results)]
            self.fitness = [ev.reward for ev in results]
        else:
            children = self._offspring()
            results = self._evaluate(children, evaluate, batch)
            if len(results) == len(children):
                self._survive(children, [ev.reward for ev in results])
        self.generation += 1
        return len(children), len(results)

    def rescore(self, evaluate: EvaluateBatch, batch: int = 1) -> int:
        """Re-evaluate the population through ``evaluate`` (after the caller changed what it
        evaluates on, e.g. a new set of training worlds), in order, ``batch`` at a time:
        its fitness becomes the new rewards and the best so far becomes the best of the
        re-scored population (the old best was judged by the old evaluation). When the
        budget ends part-way only the re-scored individuals are kept, so every fitness is
        from the new evaluation (an empty population starts afresh at the next
        :meth:`step`). Uses no random draws. Returns how many were re-scored."""
        self.best_tree, self.best_reward = None, -math.inf  # _evaluate tracks the new one
        results = self._evaluate(self.population, evaluate, batch)
        self.population = self.population[:len(results)]
        self.fitness = [ev.reward for ev in results]
        return len(results)

    # --- one generation ------------------------------------------------------------------
    def _initial(self) -> list[Tree]:
        out: list[Tree] = []
        seen: set[Tree] = set()
        for _ in range(self.params.population):
            for _ in range(ATTEMPTS):
                tree = self.ops.initial(self.rng)
                if tree not in seen:
                    seen.add(tree)
                    out.append(tree)
                    break
        return out

    def _offspring(self) -> list[Tree]:
        p, rng, pop = self.params, self.rng, self.population
        seen: set[Tree] = set(pop)
        children: list[Tree] = []
        n = p.population
        n_co = round(p.crossover * n) // 2 * 2
        co_parents = knockout_tournament(self.fitness, n_co, rng)
        for _ in range(p.crossover_offspring):
            unused = list(co_parents)
            attempts = 0
            while len(unused) >= 2 and attempts < ATTEMPTS:
                i, j = (int(k) for k in rng.choice(len(unused), 2, replace=False))
                pair = self.ops.crossover(pop[unused[i]], pop[unused[j]], rng)
                if pair is None or pair[0] == pair[1] or pair[0] in seen or pair[1] in seen:
                    attempts += 1
                    continue
                seen.update(pair)
                children += pair
                unused = [u for k, u in enumerate(unused) if k not in (i, j)]
                attempts = 0
        chosen = set(co_parents)
        pool = [k for k in range(len(pop)) if k not in chosen]
        n_mut = round((1.0 - p.crossover) * n)
        for w in knockout_tournament([self.fitness[k] for k in pool], n_mut, rng):
            for _ in range(p.mutation_offspring):
                for _ in range(ATTEMPTS):
                    child = self.ops.mutate(pop[pool[w]], rng)
                    if child is not None and child not in seen:
                        seen.add(child)
                        children.append(child)
                        break
        return children

    def _survive(self, children: list[Tree], fitness: list[float]) -> None:
        everyone = self.population + children
        scores = self.fitness + fitness
        n = self.params.population
        top = elites(scores, round(self.params.elite_fraction * n))
        taken = set(top)
        rest = [k for k in range(len(everyone)) if k not in taken]
        won = knockout_tournament([scores[k] for k in rest], n - len(top), self.rng)
        keep = top + [rest[w] for w in won]
        self.population = [everyone[k] for k in keep]
        self.fitness = [scores[k] for k in keep]

    def _evaluate(self, trees: list[Tree], evaluate: EvaluateBatch,
                  batch: int) -> list[Evaluation]:
        """Evaluate ``trees`` in order, ``batch`` at a time; stops at the budget."""
        out: list[Evaluation] = []
        for start in range(0, len(trees), batch):
            texts = [str(t) for t in trees[start:start + batch]]
            results = evaluate(texts)
            for ev in results:
                if ev.reward > self.best_reward:
                    self.best_tree, self.best_reward = ev.tree, ev.reward
            out += results
            if len(results) < len(texts):
                break
        return out
