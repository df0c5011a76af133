"""The tree model and its canonical text."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from bt_search.errors import TreeSyntaxError
from bt_search.tree.model import (
    Kind,
    Tree,
    action,
    condition,
    fallback,
    join_subtrees,
    not_,
    parse,
    sequence,
    split_subtrees,
)
from tests.conftest import MANUAL_TREE_TEXT

names = st.sampled_from(["a", "b", "go_to_comms", "0", "6", "x-1", "v.2"])
leaves = st.one_of(names.map(action), names.map(condition), names.map(lambda n: not_(condition(n))))
trees = st.recursive(
    leaves,
    lambda kids: st.one_of(
        st.lists(kids, min_size=1, max_size=4).map(lambda c: fallback(*c)),
        st.lists(kids, min_size=1, max_size=4).map(lambda c: sequence(*c)),
    ),
    max_leaves=25,
)


@given(trees)
def test_parse_inverts_str(t: Tree) -> None:
    assert parse(str(t)) == t
    assert hash(parse(str(t))) == hash(t)


@given(trees)
def test_paths_address_every_node_in_preorder(t: Tree) -> None:
    listed = list(t.nodes())
    assert len(listed) == t.size()
    assert listed[0] == ((), t)
    for path, node in listed:
        assert t.at(path) == node
    paths = [p for p, _ in listed]
    assert paths == sorted(paths)  # pre-order is lexicographic order of paths


@given(trees)
def test_prune_keeping_everything_is_identity(t: Tree) -> None:
    assert t.prune(p for p, _ in t.nodes()) == t


def test_canonical_text_and_authors_not_spelling() -> None:
    t = parse("?(->((mine_found) ?( <!>((is_armed)) [disarm])) ->([coverage]))")
    assert str(t) == "? ( -> ( (mine_found) ? ( ! ( (is_armed) ) [disarm] ) ) -> ( [coverage] ) )"
    assert parse(MANUAL_TREE_TEXT).size() == 25


def test_split_and_join_level1_subtrees() -> None:
    t = parse(MANUAL_TREE_TEXT)
    subs = split_subtrees(t)
    assert len(subs) == 5 and all(s.kind is Kind.SEQUENCE for s in subs)
    assert str(subs[-1]) == "-> ( [coverage] )"
    assert join_subtrees(subs) == t


def test_prune_keeps_only_activated_nodes() -> None:
    t = parse("? ( -> ( (a) [x] ) -> ( [y] ) )")
    pruned = t.prune([(), (0,), (0, 0), (1,), (1, 0)])
    assert str(pruned) == "? ( -> ( (a) ) -> ( [y] ) )"


@pytest.mark.parametrize(
    ("text", "position", "fragment"),
    [
        ("? ( [a]", 7, "unbalanced brackets: '(' opened after '?' at position 0"),
        ("? ( [a] ) )", 10, "extra ')'"),
        ("! ( [a] )", 0, "not-decorator"),
        ("? ( )", 0, "needs at least one child"),
        ("? ( [a b] )", 4, "unexpected token '[a'"),
        ("", 0, "empty tree text"),
        ("? [a]", 2, "expected '(' after '?'"),
        ("? ( {z} )", 4, "unexpected token '{z}'"),
    ],
)
def test_parse_errors_name_position_and_token(text: str, position: int, fragment: str) -> None:
    with pytest.raises(TreeSyntaxError) as e:
        parse(text)
    assert e.value.position == position
    assert fragment in str(e.value)
    assert f"position {position}" in str(e.value)
