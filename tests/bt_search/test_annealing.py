"""Simulated annealing over ordered lists of level-1 subtrees."""

from __future__ import annotations

import zlib
from collections.abc import Sequence

import numpy as np
import pytest

from bt_search.evaluation.evaluator import Evaluation, Evaluator
from bt_search.grammar.core import make_grammar
from bt_search.search.annealing import MOVES, anneal, insert_one, remove_one, swap_two
from bt_search.tree.model import Tree, join_subtrees, parse, split_subtrees
from tests.conftest import MANUAL_TREE_TEXT, MARINE_GROUPS

MANUAL = parse(MANUAL_TREE_TEXT)
DEFAULT = split_subtrees(MANUAL)[-1]
SUBTREES = list(split_subtrees(MANUAL)[:-1])
POOL = [*SUBTREES, parse("-> ( (likely_target_found) [go_to_likely_target] )"),
        parse("-> ( [random_walk] )"), parse("-> ( (mine_found) [disarm] )")]


def fake_evaluate(texts: Sequence[str]) -> list[Evaluation]:
    """A deterministic stand-in for f: a hash of the text."""
    out = []
    for t in texts:
        r = (zlib.crc32(t.encode()) % 1000) / 100.0
        out.append(Evaluation(t, r, (r,), t))
    return out


@pytest.mark.parametrize("move", MOVES)
def test_moves_keep_trees_valid(move: object) -> None:
    rng = np.random.default_rng(0)
    grammar = make_grammar("structured", MARINE_GROUPS, "coverage")
    state = list(SUBTREES)
    for _ in range(50):
        cand = move(state, POOL, rng)  # type: ignore[operator]
        if cand is None or len(cand) < 2:  # anneal(min_subtrees=2) never proposes these
            continue
        assert cand and all(isinstance(t, Tree) for t in cand)
        tree = join_subtrees([*cand, DEFAULT])
        assert parse(str(tree)) == tree
        assert split_subtrees(tree)[-1] == DEFAULT
        assert grammar.derivation(tree) is not None, f"not derivable: {tree}"
        state = cand


def test_move_preconditions() -> None:
    rng = np.random.default_rng(0)
    one = [SUBTREES[0]]
    assert swap_two(one, POOL, rng) is None
    assert remove_one(one, POOL, rng) is None
    assert insert_one(list(POOL), POOL, rng) is None


def test_min_subtrees_is_respected() -> None:
    seen: list[str] = []

    def evaluate(texts: Sequence[str]) -> list[Evaluation]:
        seen.extend(texts)
        return fake_evaluate(texts)

    anneal(SUBTREES[:2], 0.0, POOL, evaluate, np.random.default_rng(1), iterations=100,
           default_subtree=DEFAULT, min_subtrees=2)
    assert seen
    assert all(len(split_subtrees(parse(t))) >= 3 for t in seen)


def test_annealing_never_returns_worse_than_its_start_and_keeps_the_default_last() -> None:
    seen: list[str] = []

    def evaluate(texts: Sequence[str]) -> list[Evaluation]:
        seen.extend(texts)
        return fake_evaluate(texts)

    start = str(join_subtrees([*SUBTREES, DEFAULT]))
    start_f = fake_evaluate([start])[0].reward
    for seed in range(5):
        result = anneal(SUBTREES, start_f, POOL, evaluate, np.random.default_rng(seed),
                        iterations=200, patience=20, default_subtree=DEFAULT)
        assert result.best_reward >= start_f
        assert result.best_tree is not None
        if result.best_reward > start_f:
            assert fake_evaluate([result.best_tree])[0].reward == result.best_reward
    assert seen
    for t in seen:
        assert split_subtrees(parse(t))[-1] == DEFAULT


def test_annealing_improves_a_multiplication_tree() -> None:
    ev = Evaluator("multiplication", {}, [0])
    start = parse("? ( -> ( (0) [0] ) -> ( [1] ) )")
    pool = [parse(t) for t in ("-> ( (0) [0] )", "-> ( [1] )", "-> ( (2) (3) [6] )",
                               "-> ( (2) [2] )", "-> ( (3) [3] )", "-> ( [4] )",
                               "-> ( (1) [5] )")]
    f0 = ev.evaluate(str(start)).reward
    result = anneal(list(split_subtrees(start)), f0, pool, ev.evaluate_many,
                    np.random.default_rng(3), iterations=400, patience=50, min_subtrees=2)
    assert result.best_reward == 1.0
    assert result.iterations <= 400
