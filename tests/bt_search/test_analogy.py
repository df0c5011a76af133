"""Analogous groups: the renaming of one group's leaves to another's, and the SA move that
adds a subtree's analogue (one cube's job suggesting the next one's)."""

from __future__ import annotations

import numpy as np
import pytest

from bt_search.api import as_scenario
from bt_search.errors import UserInputError
from bt_search.grammar.core import make_grammar
from bt_search.grammar.groups import Group
from bt_search.grammar.rollout import DEFAULT_ROLLOUT
from bt_search.scenario.loader import scenario_from_text
from bt_search.search.analogy import analogue_texts, renamed, renamings
from bt_search.search.annealing import state_of, state_text
from bt_search.search.inner_moves import sa_moves
from bt_search.tree.model import parse, split_subtrees

PP3 = as_scenario("pickplace-3")
JOB0 = ("-> ( [localise] ? ( (have_block) -> ( [tuck] [move_pick0] [down] [pick] ) ) "
        "[up] [move_place] [down] [place] )")
JOB1 = JOB0.replace("move_pick0", "move_pick1")


def test_groups_of_one_shape_are_analogous_position_by_position() -> None:
    rs = renamings(PP3.groups)
    # fetch0, fetch1, fetch2 pairwise (6 ordered pairs); deliver has 4 actions, no analogue
    assert len(rs) == 6
    assert rs[0] == ({"move_pick0": "move_pick1"}, {"cube0_placed": "cube1_placed"})
    assert renamed(parse(JOB0), rs[0]) == parse(JOB1)
    assert renamed(parse("-> ( ! ( (cube0_placed) ) [up] )"), rs[1]) == parse(
        "-> ( ! ( (cube2_placed) ) [up] )")
    same = (Group("a", ("x", "y"), ("c",)), Group("b", ("x", "y"), ("c",)))
    assert renamings(same) == []  # every leaf stands for itself: nothing to suggest
    assert renamings((Group("a", ("x",)), Group("b", ("y", "z")))) == []


def test_the_analogues_of_a_tree_add_one_renamed_subtree_anywhere() -> None:
    rs = renamings(PP3.groups)
    tree = parse(f"? ( (task_done) {JOB0} )")
    texts = analogue_texts(tree, rs)
    # JOB0 for cube 1 and for cube 2, at any of 3 places; (task_done) has no analogue
    assert len(texts) == 2 * 3
    assert f"? ( (task_done) {JOB0} {JOB1} )" in texts
    assert f"? ( {JOB1} (task_done) {JOB0} )" in texts
    for t in texts:
        assert len(split_subtrees(parse(t))) == 3
    # an analogue already there is not added again; the default subtree stays last
    both = parse(f"? ( {JOB0} {JOB1} -> ( [up] ) )")
    out = analogue_texts(both, rs[:1], default_subtree=parse("-> ( [up] )"))
    assert out == []
    one = parse(f"? ( {JOB0} -> ( [up] ) )")
    out = analogue_texts(one, rs[:1], default_subtree=parse("-> ( [up] )"))
    assert out == [f"? ( {JOB1} {JOB0} -> ( [up] ) )", f"? ( {JOB0} {JOB1} -> ( [up] ) )"]


def test_the_analogue_move_proposes_the_next_cube_s_job_inside_the_grammar() -> None:
    grammar = make_grammar("structured", PP3.groups, None, max_length=PP3.learning.max_length,
                           declared=PP3.grammar)
    (move,) = sa_moves(grammar, None, DEFAULT_ROLLOUT, 1.0, ("analogue",))
    state = state_of(f"? ( (task_done) {JOB0} )", None)
    rng = np.random.default_rng(0)
    outs = {state_text(o, None) for o in (move(state, [], rng) for _ in range(40))
            if o is not None}
    assert outs and all(grammar.derivation(parse(t)) is not None for t in outs)
    assert any(JOB1 in t for t in outs) and any(JOB0.replace("0", "2") in t for t in outs)
    # a grammar without analogous groups: the move never applies
    mult = as_scenario("multiplication")
    g = make_grammar("structured", mult.groups, mult.default_action)
    (none,) = sa_moves(g, None, DEFAULT_ROLLOUT, 1.0, ("analogue",))
    s = state_of("? ( -> ( (0) [1] ) -> ( [2] ) )", None)
    assert all(none(s, [], rng) is None for _ in range(5))


def test_analogue_is_a_move_a_scenario_may_list() -> None:
    text = ("name: m\ntask: multiplication\n"
            "learning: {regrow_weight: 0.5, sa_inner_moves: [regrow, analogue]}\n")
    sc = scenario_from_text(text, "m.yaml")
    assert sc.learning.sa_inner_moves == ("regrow", "analogue")
    with pytest.raises(UserInputError, match="analogue"):
        scenario_from_text(text.replace("analogue]", "analog]"), "m.yaml")
