"""The two GP methods as searches the learner can run: ``gp`` (free n-ary trees over the
scenario's actions and conditions, :mod:`bt_search.search.gp_operators`) and
``gp-structured`` (level-1 subtrees of the grammar, :mod:`bt_search.search.gp_structured`)."""

from __future__ import annotations

import numpy as np

from bt_search.grammar.core import Grammar
from bt_search.grammar.rollout import RolloutPolicy
from bt_search.search.gp import GeneticSearch, GpParameters, Operators
from bt_search.search.gp_operators import Alphabet, crossover, mutate, random_tree
from bt_search.search.gp_structured import StructuredOperators
from bt_search.search.settings import LearningConfig

GP_SEARCHES = ("gp", "gp-structured")
"""The ``search`` names of :class:`~bt_search.search.methods.MethodSettings` run by GP."""


def gp_parameters(config: LearningConfig) -> GpParameters:
    """The ``gp_*`` learning keys as :class:`GpParameters`."""
    return GpParameters(config.gp_population, config.gp_elite_fraction, config.gp_crossover,
                        config.gp_mutation_add, config.gp_mutation_delete,
                        config.gp_initial_length, config.gp_crossover_offspring,
                        config.gp_mutation_offspring)


def alphabet_of(grammar: Grammar, max_length: int) -> Alphabet:
    """Every action and condition of ``grammar``'s groups (and its default action), in
    order, with negated conditions."""
    actions = [a for g in grammar.groups for a in g.actions]
    if grammar.default_action is not None:
        actions.append(grammar.default_action)
    conditions = [c for g in grammar.groups for c in g.conditions]
    return Alphabet(tuple(dict.fromkeys(actions)), tuple(dict.fromkeys(conditions)), True,
                    max_length)


def free_operators(alphabet: Alphabet, params: GpParameters) -> Operators:
    """The ``gp`` operators over ``alphabet``."""
    return Operators(
        lambda rng: random_tree(alphabet, params.initial_length, rng),
        lambda a, b, rng: crossover(a, b, alphabet, rng),
        lambda t, rng: mutate(t, alphabet, rng, params.mutation_add, params.mutation_delete))


def make_genetic_search(search: str, grammar: Grammar, config: LearningConfig,
                        rng: np.random.Generator, rollout: RolloutPolicy) -> GeneticSearch:
    """The GP search ``search`` (one of :data:`GP_SEARCHES`) over ``grammar``'s leaves."""
    params = gp_parameters(config)
    if search == "gp":
        ops = free_operators(alphabet_of(grammar, config.max_length), params)
    elif search == "gp-structured":
        ops = StructuredOperators(grammar, rollout, params.mutation_add,
                                  params.mutation_delete).operators()
    else:
        raise ValueError(f"not a GP search: {search!r}")
    return GeneticSearch(ops, params, rng)
