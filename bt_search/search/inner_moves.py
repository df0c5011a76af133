"""SA's moves inside the grammar, built from the edits of
:mod:`bt_search.search.subtree_moves`: a regrowth, a pruning, a shift, a growth, a fresh
level-1 subtree, an analogue of a subtree (:mod:`bt_search.search.analogy`), and two of
them in a row; :func:`sa_moves` mixes the ones a scenario lists (``sa_inner_moves``) with
the paper's three."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import partial

import numpy as np

from bt_search.grammar.core import Grammar
from bt_search.grammar.rollout import DEFAULT_ROLLOUT, RolloutPolicy, complete
from bt_search.grammar.words import Word, word_text, word_tokens
from bt_search.search.analogy import analogue_texts, renamings
from bt_search.search.annealing import MOVES, Move, state_of, state_text
from bt_search.search.subtree_moves import (
    Span,
    growths,
    inner_spans,
    pruned_texts,
    regrow,
    shifted_texts,
)
from bt_search.tree.model import Tree, parse

CACHED = 256
"""Trees whose derivations a move keeps (then it starts afresh)."""
EDITS_TRIED = 24
"""Candidates an edit move parses at most (a large state has thousands of shifts, most of
them outside the grammar: parsing them all made an SA iteration take seconds)."""


def edit_move(grammar: Grammar, default_subtree: Tree | None,
              candidates: Callable[[Tree], list[str]]) -> Move:
    """An SA move: one of ``candidates(tree)`` (the texts of
    :func:`~bt_search.search.subtree_moves.pruned` or
    :func:`~bt_search.search.subtree_moves.shifted`: :func:`pruned_texts`,
    :func:`shifted_texts`) that the grammar derives,
    drawn uniformly (the candidates are tried in a random order and the first the grammar
    derives is taken, so only as many are parsed as it takes: at most :data:`EDITS_TRIED`,
    then the move does not apply and SA draws another). The candidates of the last
    :data:`CACHED` states are kept: SA moves from one state many times."""
    made: dict[str, list[str]] = {}

    def move(state: list[Tree], pool: Sequence[Tree],
             rng: np.random.Generator) -> list[Tree] | None:
        text = state_text(state, default_subtree)
        options = made.get(text)
        if options is None:
            if len(made) >= CACHED:
                made.clear()
            options = made[text] = candidates(parse(text))
        for k in rng.permutation(len(options))[:EDITS_TRIED]:
            if grammar.derivation(parse(options[int(k)])) is not None:
                return state_of(options[int(k)], default_subtree)
        return None

    return move


def regrow_move(grammar: Grammar, default_subtree: Tree | None,
                policy: RolloutPolicy = DEFAULT_ROLLOUT) -> Move:
    """An SA move (:data:`bt_search.search.annealing.Move`): the state's tree regrown inside
    one of its level-1 subtrees (``grammar`` without shortcuts, so that it parses the
    subtrees rather than taking them whole)."""

    parsed: dict[str, tuple[Word, list[Span]]] = {}  # a state is regrown from many times

    def move(state: list[Tree], pool: Sequence[Tree],
             rng: np.random.Generator) -> list[Tree] | None:
        text = state_text(state, default_subtree)
        tree = parse(text)
        if text not in parsed:
            if len(parsed) >= CACHED:
                parsed.clear()
            parsed[text] = inner_spans(grammar, tree)
        out = regrow(grammar, tree, rng, policy, parsed[text])
        return None if out is None else state_of(str(out), default_subtree)

    return move


def fresh_move(grammar: Grammar, default_subtree: Tree | None,
               policy: RolloutPolicy = DEFAULT_ROLLOUT) -> Move:
    """An SA move: a level-1 subtree derived afresh (a rollout of ``grammar.shortcut_lhs``
    in place, the rest of the tree kept) put at a random place among the state's subtrees;
    the paper's insertion draws from the learned subtrees only, so a subgoal none of them
    does (a third cube's job) would wait for MCDAGS. None if the grammar does not derive
    the result (a root that takes no more subtrees)."""
    symbol = grammar.shortcut_lhs

    def move(state: list[Tree], pool: Sequence[Tree],
             rng: np.random.Generator) -> list[Tree] | None:
        at = int(rng.integers(len(state) + 1))
        tokens = word_tokens(state_text(state, default_subtree))  # "? ( s1 s2 ... )"
        k = 2 + sum(len(word_tokens(str(z))) for z in state[:at])
        word = complete(grammar, (*tokens[:k], symbol, *tokens[k:]), rng, policy)
        tree = parse(word_text(word))
        if grammar.derivation(tree) is None:
            return None
        return state_of(str(tree), default_subtree)

    return move


def mixed_move(move: Move, weight: float, others: Sequence[Move]) -> Move:
    """One move that is ``move`` with probability ``weight``, else one of ``others`` drawn
    uniformly."""

    def mixed(state: list[Tree], pool: Sequence[Tree],
              rng: np.random.Generator) -> list[Tree] | None:
        if rng.random() < weight:
            return move(state, pool, rng)
        return others[int(rng.integers(len(others)))](state, pool, rng)

    return mixed


def twice_move(moves: Sequence[Move]) -> Move:
    """An SA move that makes two of ``moves`` in a row (each drawn uniformly, the second from
    the first's result): a way off a plateau where each change alone is no better (a
    subtree rebuilt and another added). None if either does not apply."""

    def twice(state: list[Tree], pool: Sequence[Tree],
              rng: np.random.Generator) -> list[Tree] | None:
        first = moves[int(rng.integers(len(moves)))](state, pool, rng)
        if first is None:
            return None
        return moves[int(rng.integers(len(moves)))](first, pool, rng)

    return twice


INNER_MOVES = ("regrow", "prune", "shift", "grow", "fresh", "twice", "analogue")
"""The moves inside the grammar SA may draw (``sa_inner_moves``), by name: a regrowth
(:func:`regrow_move`), a pruning and a shift (:func:`edit_move` of :func:`pruned_texts`,
:func:`shifted_texts`), a growth (of :func:`growths`), a fresh subtree (:func:`fresh_move`),
two of the others listed in a row (:func:`twice_move`), and a level-1 subtree's analogue
for an analogous group added (:func:`edit_move` of
:func:`~bt_search.search.analogy.analogue_texts`); the last two are not in the default
list."""

DEFAULT_INNER_MOVES = INNER_MOVES[:5]
"""``sa_inner_moves``' default: the five single moves."""


def sa_moves(grammar: Grammar, default_subtree: Tree | None, policy: RolloutPolicy,
             weight: float, inner: Sequence[str] = DEFAULT_INNER_MOVES) -> tuple[Move, ...]:
    """SA's moves: the paper's three (:data:`~bt_search.search.annealing.MOVES`), and with
    ``weight`` > 0 (``regrow_weight``) a move inside the grammar with that probability: one
    of ``inner`` (names in :data:`INNER_MOVES`), equally often."""
    if weight <= 0.0:
        return MOVES
    made: dict[str, Callable[[], Move]] = {
        "regrow": lambda: regrow_move(grammar, default_subtree, policy),
        "prune": lambda: edit_move(grammar, default_subtree, pruned_texts),
        "shift": lambda: edit_move(grammar, default_subtree, shifted_texts),
        "grow": lambda: edit_move(grammar, default_subtree, growths(grammar)),
        "fresh": lambda: fresh_move(grammar, default_subtree, policy),
        "analogue": lambda: edit_move(grammar, default_subtree, partial(
            analogue_texts, renamings_=renamings(grammar.groups),
            default_subtree=default_subtree))}
    single = {name: made[name]() for name in inner if name != "twice"}
    if "twice" in inner:  # two in a row of the single moves listed (none listed: all five)
        single["twice"] = twice_move(list(single.values())
                                     or [made[n]() for n in DEFAULT_INNER_MOVES])
    inside = [single[name] for name in inner]
    return (mixed_move(mixed_move(inside[0], 1 / len(inside), inside[1:]), weight, MOVES),)
