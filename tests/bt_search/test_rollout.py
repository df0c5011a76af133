"""Rollout policies: guarded fresh subtrees and completion from the incumbent."""

from __future__ import annotations

import numpy as np
import pytest

from bt_search.evaluation.evaluator import Evaluation
from bt_search.grammar.core import make_grammar
from bt_search.grammar.rollout import RolloutPolicy, complete, complete_slow
from bt_search.grammar.words import root_items, shortcut_symbol
from bt_search.search.mcdags import DagSearch
from bt_search.tasks.multiplication import MultiplicationTask
from bt_search.tree.model import Kind, parse, split_subtrees

MULT = MultiplicationTask()
INCUMBENT = [parse(t) for t in ("-> ( (0) [0] )", "-> ( (2) [6] )", "-> ( (3) [3] )",
                                "-> ( [1] )")]
GRAMMAR = make_grammar("structured", MULT.groups, None).with_shortcuts(INCUMBENT)
SYMBOLS = tuple(shortcut_symbol(t) for t in INCUMBENT)


def test_completion_from_the_incumbent_inserts_one_fresh_subtree() -> None:
    """``? ( z0 <s> <s+> )`` with the incumbent always completing ``<s+>``: the incumbent
    with one fresh subtree after z0 (its items never repeated), and still a derivation."""
    word = ("?", "(", SYMBOLS[0], "<s>", "<s+>", ")")
    policy = RolloutPolicy(length_bias=2.0, incumbent_weight=1.0)
    rng = np.random.default_rng(0)
    fresh = set()
    for _ in range(100):
        done = complete(GRAMMAR, word, rng, policy, SYMBOLS)
        assert GRAMMAR.is_terminal(done)
        items = root_items(done)
        assert items[0] == SYMBOLS[0]
        rest = [z for z in SYMBOLS[1:] if z != items[1]]
        assert items[2:] == rest
        fresh.add(items[1])
    assert len(fresh) > 5  # the slot itself is still random


def test_without_weight_the_incumbent_changes_nothing() -> None:
    word = ("?", "(", "<s>", "<s+>", ")")
    policy = RolloutPolicy(length_bias=2.0)
    for seed in range(20):
        a = complete(GRAMMAR, word, np.random.default_rng(seed), policy, SYMBOLS)
        b = complete_slow(GRAMMAR, word, np.random.default_rng(seed), policy)
        assert a == b


@pytest.mark.parametrize("weight", [0.0, 1.0])
def test_guarded_weight_makes_fresh_subtrees_start_with_conditions(weight: float) -> None:
    grammar = make_grammar("structured", MULT.groups, None)
    policy = RolloutPolicy(length_bias=2.0, guarded_weight=weight)
    rng = np.random.default_rng(1)
    firsts = []
    for _ in range(200):
        tree = grammar.to_tree(complete(grammar, grammar.start, rng, policy))
        firsts += [sub.children[0].kind for sub in split_subtrees(tree)]
    acting = sum(k is Kind.ACTION for k in firsts) / len(firsts)
    if weight == 1.0:
        assert acting == 0.0
    else:
        assert acting > 0.5  # the length bias favours ``-> ( [a] )``


def test_root_items_reads_derived_and_shortcut_items() -> None:
    out = ["?", "(", SYMBOLS[0], "->", "(", "!", "(", "(1)", ")", "[2]", ")", SYMBOLS[3]]
    assert root_items(out) == [SYMBOLS[0], "{-> ( ! ( (1) ) [2] )}", SYMBOLS[3]]


def test_search_keeps_the_incumbent_to_grammar_shortcuts_and_updates_it() -> None:
    search = DagSearch(GRAMMAR, np.random.default_rng(0),
                       rollout=RolloutPolicy(incumbent_weight=0.5))
    search.set_incumbent("? ( -> ( (0) [0] ) -> ( (1) ) -> ( [1] ) )", 0.5)
    assert search.incumbent == (SYMBOLS[0], SYMBOLS[3])  # the guard is no shortcut

    def evaluate(texts: list[str]) -> list[Evaluation]:
        return [Evaluation(t, r, (r,), t) for t in texts
                for r in [MULT.episode(parse(t)).reward]]

    search.run(300, evaluate)
    assert search.incumbent_reward == search.best_reward > 0.5
    best = split_subtrees(parse(search.best_tree or ""))
    assert search.incumbent == tuple(shortcut_symbol(t) for t in best
                                     if t in set(GRAMMAR.shortcuts))


def test_a_search_in_context_samples_insertions_into_the_incumbent() -> None:
    """From a 0.875 basin, with ``incumbent_weight`` many of a round's trees are the
    incumbent with one subtree inserted (where the missing rule must go); without it almost
    none are."""
    incumbent = "? ( " + " ".join(str(t) for t in INCUMBENT) + " )"
    items = [str(t) for t in INCUMBENT]

    def insertions(weight: float) -> int:
        count = 0
        for seed in range(3):
            search = DagSearch(GRAMMAR, np.random.default_rng(seed), uct_c=0.5,
                               rollout=RolloutPolicy(0.5, 2.0, 0.8, weight))
            search.set_incumbent(incumbent, MULT.episode(parse(incumbent)).reward)
            seen: list[str] = []

            def evaluate(texts: list[str], seen: list[str] = seen) -> list[Evaluation]:
                seen.extend(texts)
                return [Evaluation(t, r, (r,), t) for t in texts
                        for r in [MULT.episode(parse(t)).reward]]

            search.run(300, evaluate)
            for text in seen:
                subs = [str(t) for t in split_subtrees(parse(text))]
                count += len(subs) == len(items) + 1 and any(
                    subs[:k] + subs[k + 1:] == items for k in range(len(subs)))
        return count

    with_context, without = insertions(0.8), insertions(0.0)
    assert with_context >= 45  # measured: 89 of 900
    assert without <= 10  # measured: 2 of 900
