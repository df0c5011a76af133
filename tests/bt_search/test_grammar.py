"""The grammar of Table I, its variants, and derivations (forward, backward, random)."""

from __future__ import annotations

import grimp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bt_search.errors import GrammarError
from bt_search.grammar.core import VARIANTS, Grammar, make_grammar
from bt_search.grammar.groups import Group
from bt_search.grammar.rollout import complete, complete_slow, random_tree, random_word
from bt_search.grammar.words import Word, in_subtree_context, is_nonterminal, subtree_span
from bt_search.tasks.multiplication import MultiplicationTask
from bt_search.tree.model import Kind, Tree, parse
from tests.conftest import MANUAL_TREE_TEXT, MARINE_GROUPS

GRAMMARS = {v: make_grammar(v, MARINE_GROUPS, "coverage") for v in VARIANTS}
MULT = MultiplicationTask()
MULT_GRAMMARS = {v: make_grammar(v, MULT.groups, None) for v in VARIANTS}


def group_of(subtree: Tree, groups: tuple[Group, ...]) -> list[Group]:
    acts = subtree.leaf_names(Kind.ACTION)
    conds = subtree.leaf_names(Kind.CONDITION)
    return [g for g in groups if acts <= set(g.actions) and conds <= set(g.conditions)]


def check_structure(t: Tree, g: Grammar) -> None:
    """The paper's structure rules for the structured variants."""
    assert t.kind is Kind.FALLBACK
    subs = list(t.children)
    if g.default_action is not None:
        assert str(subs.pop()) == f"-> ( [{g.default_action}] )"
    assert len(subs) >= 2
    for s in subs:
        assert s.kind is Kind.SEQUENCE
        assert group_of(s, g.groups), f"{s} mixes groups"
        leaves = [n for _, n in s.nodes() if n.kind.is_leaf]
        assert len(leaves) == len({(n.kind, n.name) for n in leaves}), f"{s} repeats a leaf"
        assert len(s.children) >= 1
        _conditions_left_of_actions(s)
        for c in s.children:
            assert c.kind is not Kind.SEQUENCE
            if c.kind is Kind.FALLBACK:
                assert len(c.children) >= 2
                for d in c.children:
                    assert d.kind in (Kind.ACTION, Kind.CONDITION, Kind.NOT)
                _conditions_left_of_actions(c)


def _conditions_left_of_actions(node: Tree) -> None:
    kinds = [c.kind for c in node.children]
    if Kind.ACTION in kinds:
        first_action = kinds.index(Kind.ACTION)
        after = kinds[first_action:]
        assert all(k is not Kind.CONDITION and k is not Kind.NOT for k in after), node


@settings(max_examples=150, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), variant=st.sampled_from(VARIANTS),
       domain=st.sampled_from(["marine", "multiplication"]))
def test_random_derivations_obey_the_variant_rules(seed: int, variant: str, domain: str) -> None:
    g = (GRAMMARS if domain == "marine" else MULT_GRAMMARS)[variant]
    t = random_tree(g, np.random.default_rng(seed))
    assert parse(str(t)) == t
    assert len(str(t).split()) <= g.max_length + 20
    if variant == "no_structure":
        assert Kind.NOT not in {n.kind for _, n in t.nodes()}
        assert t.kind in (Kind.FALLBACK, Kind.SEQUENCE)
        return
    check_structure(t, g)
    if variant == "no_groups":
        assert len(g.groups) == 1
    if variant == "no_default":
        assert g.default_action is None


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), variant=st.sampled_from(VARIANTS),
       steps=st.integers(1, 30))
def test_backward_inverts_forward(seed: int, variant: str, steps: int) -> None:
    g = GRAMMARS[variant]
    rng = np.random.default_rng(seed)
    word = g.start
    for _ in range(steps):  # a random partial derivation
        apps = g.applications(word)
        if not apps:
            break
        i, p = apps[int(rng.integers(len(apps)))]
        previous, word = word, g.apply(word, i, p)
    else:
        previous = None
    back = g.backward(word)
    for prev, i, p in back:
        assert p in g.productions_at(prev, i)
        assert g.apply(prev, i, p) == word
    if previous is not None:
        assert previous in [b[0] for b in back]


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), variant=st.sampled_from(VARIANTS))
def test_fast_completion_matches_the_reference_draw_for_draw(seed: int, variant: str) -> None:
    g = GRAMMARS[variant].with_shortcuts([parse("-> ( (mine_found) [disarm] )")])
    a = complete(g, g.start, np.random.default_rng(seed))
    b = complete_slow(g, g.start, np.random.default_rng(seed))
    assert a == b


def test_manual_marine_tree_is_derivable() -> None:
    g = GRAMMARS["structured"]
    steps = g.derivation(parse(MANUAL_TREE_TEXT))
    assert steps is not None
    word = g.start
    for i, p in steps:
        assert p in g.productions_at(word, i)
        word = g.apply(word, i, p)
    assert g.to_tree(word) == parse(MANUAL_TREE_TEXT)


def test_optimal_multiplication_tree_is_derivable_and_scores_one() -> None:
    best = MULT.optimal_tree()
    assert best is not None
    assert MULT.episode(best).reward == 1.0
    assert MULT_GRAMMARS["structured"].derivation(best) is not None


@pytest.mark.parametrize("text", [
    "? ( -> ( [report] [disarm] ) -> ( [coverage] ) )",  # two groups in one subtree
    "? ( -> ( [go_to_comms] [go_to_comms] ) -> ( [report] ) -> ( [coverage] ) )",  # repeat
    "? ( -> ( [report] (in_comms) ) -> ( [report] ) -> ( [coverage] ) )",  # cond right of action
    "? ( -> ( [report] ) -> ( [go_to_comms] ) )",  # no default subtree
    "? ( -> ( -> ( [report] ) ) -> ( [report] ) -> ( [coverage] ) )",  # sequence at level 2
])
def test_trees_breaking_the_structure_are_not_derivable(text: str) -> None:
    assert GRAMMARS["structured"].derivation(parse(text)) is None


def test_single_action_groups_derive_subtrees() -> None:
    g = GRAMMARS["structured"]
    assert g.derivation(parse("? ( -> ( [random_walk] ) -> ( [shortest_path] ) "
                              "-> ( [coverage] ) )")) is not None
    strict = Grammar.structured(MARINE_GROUPS, "coverage", single_action_subtrees=False)
    assert strict.derivation(parse("? ( -> ( [random_walk] ) -> ( [report] ) "
                                   "-> ( [coverage] ) )")) is None


def test_shortcut_productions() -> None:
    z = parse("-> ( (mine_found) ? ( ! ( (is_armed) ) [disarm] ) )")
    g = GRAMMARS["structured"].with_shortcuts([z, z])
    assert len(g.shortcuts) == 1
    s = [p for p in g.productions if p.shortcut]
    assert len(s) == 1 and s[0].lhs == "<s>" and s[0].rhs == ("{" + str(z) + "}",)
    word = g.apply(("?", "(", "<s>", "<s+>", "<A*>", ")"), 2, s[0])
    assert g.backward(word)[0][0] == ("?", "(", "<s>", "<s+>", "<A*>", ")")
    rng = np.random.default_rng(1)
    seen = {str(random_tree(g, rng)) for _ in range(200)}
    assert any(str(z) in t for t in seen)
    ns = GRAMMARS["no_structure"].with_shortcuts([z])
    assert [p.lhs for p in ns.productions if p.shortcut] == ["<S>"]


def test_length_bound_terminates_recursive_rules() -> None:
    g = make_grammar("no_structure", MARINE_GROUPS, None, max_length=20)
    rng = np.random.default_rng(0)
    lengths = [len(random_word(g, rng)) for _ in range(300)]
    assert max(lengths) <= 20 + 6


def test_every_nonterminal_position_lists_productions() -> None:
    g = GRAMMARS["structured"]
    word = g.start
    rng = np.random.default_rng(3)
    while not g.is_terminal(word):
        for i, s in enumerate(word):
            if is_nonterminal(s):
                assert g.productions_at(word, i), (word, i)
        apps = g.applications(word)
        i, p = apps[int(rng.integers(len(apps)))]
        word = g.apply(word, i, p)


def test_groups_without_actions_are_rejected() -> None:
    with pytest.raises(GrammarError, match="no action"):
        Grammar.structured((Group("x", (), ("c",)),))
    with pytest.raises(GrammarError, match="in no group"):
        Grammar.structured(MARINE_GROUPS, "fly")


def random_partial_word(g: Grammar, rng: np.random.Generator, steps: int) -> Word:
    word = g.start
    for _ in range(steps):
        apps = g.applications(word)
        if not apps:
            break
        i, p = apps[int(rng.integers(len(apps)))]
        word = g.apply(word, i, p)
    return word


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), variant=st.sampled_from(VARIANTS),
       steps=st.integers(0, 25))
def test_the_read_only_tables_say_what_a_step_changes(seed: int, variant: str,
                                                      steps: int) -> None:
    """What rollouts read instead of rescanning: a production's length delta is how much it
    lengthens the shortest completion, its resource delta how it changes the needs of its
    level-1 subtree, and ``fits``/``within_length`` are the filter ``productions_at`` is."""
    g = GRAMMARS[variant]
    word = random_partial_word(g, np.random.default_rng(seed), steps)
    for i, p in g.applications(word):
        after = g.apply(word, i, p)
        assert g.min_length(after) == g.min_length(word) + g.length_deltas[p.index]
        if g.structured_rules and in_subtree_context(word[i]):
            start, end = subtree_span(word, i)
            before = g.span_counts(word, start, end)
            counts = g.span_counts(after, start, end + len(p.rhs) - 1)
            assert counts == tuple(b + d for b, d in zip(before, g.resource_deltas[p.index],
                                                         strict=True))
    for i, s in enumerate(word):
        if not is_nonterminal(s):
            continue
        options = list(g.productions_for(s))
        assert options == [p for p in g.productions if p.lhs == s]
        if g.structured_rules and in_subtree_context(s):
            start, end = subtree_span(word, i)
            options = [p for p in options
                       if g.fits(p, g.span_counts(word, start, end), word[start:end])]
        assert g.productions_at(word, i) == g.within_length(options, g.min_length(word))


def test_fits_refuses_repeated_leaves_and_unfinishable_subtrees() -> None:
    g = MULT_GRAMMARS["structured"]  # one group: 7 actions, 4 conditions
    place = {p.leaf: p for p in g.productions if p.leaf is not None}
    assert g.fits(place["[1]"], (1, 0, 0, 0), ())
    assert not g.fits(place["[1]"], (1, 0, 0, 0), ("[1]",))
    assert g.fits(place["(0)"], (0, 1, 0, 0), ("[1]",))
    assert not g.fits(place["(0)"], (0, 5, 0, 0), ())  # a fifth distinct condition
    assert g.productions_for("[1]") == ()


def test_within_length_keeps_the_shortest_when_every_option_is_too_long() -> None:
    g = make_grammar("no_structure", MARINE_GROUPS, None, max_length=20)
    options = list(g.productions_for("<r>"))  # <r> -> <l> <r> | <l>
    deltas = {len(p.rhs): g.length_deltas[p.index] for p in options}
    assert deltas[2] > deltas[1] == 0
    assert g.within_length(options, 10) == options
    assert [len(p.rhs) for p in g.within_length(options, 20)] == [1]
    assert g.within_length([], 5) == []


def test_inverse_applications_ignore_context_and_backward_applies_it() -> None:
    g = GRAMMARS["structured"]
    word = ("?", "(", "->", "(", "[report]", "<A|0>", ")", "<s+>", "<A*>", ")")
    inverse = list(g.inverse_applications(word))
    assert inverse and all(g.apply(prev, j, p) == word for prev, j, p in inverse)
    back = g.backward(word)
    assert back == [b for b in inverse if g.allows(*b)]
    # <A|0> -> [report] inverts syntactically, but the subtree would then hold [report] twice
    repeated = ("?", "(", "->", "(", "[report]", "[report]", ")", "<s+>", "<A*>", ")")
    assert any(j == 5 for _, j, _ in g.inverse_applications(repeated))
    assert not any(j == 5 for _, j, _ in g.backward(repeated))


def test_the_grammar_does_not_import_its_rollouts() -> None:
    graph = grimp.build_graph("bt_search")
    assert not graph.chain_exists(importer="bt_search.grammar.core",
                                  imported="bt_search.grammar.rollout")
    assert graph.chain_exists(importer="bt_search.grammar.rollout",
                              imported="bt_search.grammar.core")
