"""A search that handles costs: the improvement gate against a declared reference, the
quantile UCT rule, SA's temperature from the spread of rewards, and the moves inside
subtrees (regrowth and pruning), on hand-computed cases."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from bt_search.api import as_scenario
from bt_search.errors import UserInputError
from bt_search.evaluation.evaluator import Evaluation
from bt_search.grammar.core import make_grammar
from bt_search.grammar.declared import GrammarSpec, parse_lines
from bt_search.grammar.groups import Group
from bt_search.grammar.rollout import random_tree
from bt_search.scenario.loader import scenario_from_text
from bt_search.search.annealing import temperature_scale
from bt_search.search.learner import Learner
from bt_search.search.mcdags import DagSearch
from bt_search.search.subtree_moves import derivation_spans, prunings, regrow, shifts
from bt_search.tasks.multiplication import MultiplicationTask
from bt_search.tree.model import parse

MULT = MultiplicationTask()
FETCH = Group("fetch0", ("localise", "up", "tuck", "move_pick0", "down", "pick"),
              ("have_block", "cube0_placed", "task_done"))
DELIVER = Group("deliver", ("up", "move_place", "down", "place"), ("have_block", "task_done"))
PLAN = make_grammar("structured", (FETCH, DELIVER), None, declared=GrammarSpec(
    parse_lines("<s> ::= (task_done) | -> ( <seq:fetch0> <seq:deliver> )"), "table-i",
    ("fetch0", "deliver"), 1))
OPTIMUM = parse("? ( (task_done) -> ( [localise] [up] ? ( (have_block) -> ( [tuck] "
                "[move_pick0] ) ) [down] [pick] [move_place] [place] ) )")


def constant(reward: float):  # type: ignore[no-untyped-def]
    def evaluate(texts: list[str]) -> list[Evaluation]:
        return [Evaluation(t, reward, (reward,), t) for t in texts]
    return evaluate


@pytest.mark.parametrize(("reward", "reference", "edges"), [
    (-5.0, 0.0, False),    # Alg. 2's f > 0: a cost never passes
    (-5.0, -10.0, True),   # better than the declared reference: it does
    (-10.0, -10.0, False),  # equal is no improvement
    (2.0, 0.0, True),      # the paper's case, unchanged
])
def test_backward_edges_are_gated_by_the_reference(reward: float, reference: float,
                                                   edges: bool) -> None:
    s = DagSearch(make_grammar("structured", MULT.groups, None), np.random.default_rng(0),
                  reference=reference)
    calls: list[object] = []
    s.add_backward_edges = calls.append  # type: ignore[method-assign]
    s.run(5, constant(reward))
    assert bool(calls) is edges


def test_the_quantile_rule_enters_rewards_as_mid_ranks() -> None:
    s = DagSearch(make_grammar("structured", MULT.groups, None), np.random.default_rng(0),
                  selection="quantile")
    # by hand: 5 alone -> 0.5; 1 below 5 -> 0; 3 between -> 1/2; 3 again: ranks 1,2 of
    # {1,3,3,5} -> mid-rank 1.5 of 3; -9300 (an outlier) -> 0; 5 again, tied at the top of
    # {-9300,1,3,3,5,5}: 4 below, mid-rank 4.5 of 5
    assert [s.value_of(f) for f in (5.0, 1.0, 3.0, 3.0, -9300.0, 5.0)] == [
        0.5, 0.0, 0.5, 0.5, 0.0, 4.5 / 5]
    plain = DagSearch(make_grammar("structured", MULT.groups, None), np.random.default_rng(0))
    assert plain.value_of(-9300.0) == -9300.0


def test_quantile_values_stay_in_the_unit_interval_in_a_search() -> None:
    rng = np.random.default_rng(1)
    s = DagSearch(make_grammar("structured", MULT.groups, None), np.random.default_rng(0),
                  selection="quantile")

    def heavy(texts: list[str]) -> list[Evaluation]:  # a heavy-tailed cost
        out = []
        for t in texts:
            f = -float(rng.pareto(0.8)) * 100
            out.append(Evaluation(t, f, (f,), t))
        return out

    s.run(200, heavy)
    assert all(0.0 <= n.mean <= 1.0 for n in s.dag.all_nodes if n.value_n)
    assert s.best_reward == max(s.dag.rewards) or s.best_reward <= 0  # raw rewards kept apart


def test_sa_temperature_scale() -> None:
    assert temperature_scale("magnitude", -700.0, [1.0, 2.0]) == 700.0
    assert temperature_scale("magnitude", 0.0, []) == 1e-9
    # interquartile range of 0..4 is 3 - 1 = 2; before 4 neighbours, |f*|
    assert temperature_scale("spread", -15.0, [0.0, 1.0, 2.0, 3.0, 4.0]) == 2.0
    assert temperature_scale("spread", -15.0, [0.0, 4.0]) == 15.0
    assert temperature_scale("spread", -15.0, [7.0] * 5) == 1e-9


def test_derivation_spans_cover_the_word() -> None:
    found = PLAN.derivation(OPTIMUM)
    assert found is not None
    word = tuple(str(OPTIMUM).split(" "))
    spans = derivation_spans(PLAN, word, [p for _, p in found])
    assert spans[-1] == (0, len(word), "<S>")  # the root last (post-order)
    for start, end, symbol in spans:
        assert 0 <= start < end <= len(word) and symbol[0] == "<"


def test_regrowth_stays_in_the_grammar_and_changes_the_tree() -> None:
    rng = np.random.default_rng(0)
    for _ in range(30):
        out = regrow(PLAN, OPTIMUM, rng)
        assert out is not None and out != OPTIMUM
        assert PLAN.derivation(out) is not None
        assert str(out.children[0]) == "(task_done)" or out.children[0] != OPTIMUM.children[0]
    # a tree the grammar does not derive has no regrowth
    assert regrow(PLAN, parse("? ( [up] [down] )"), rng) is None


def test_prunings_are_one_node_smaller_and_derived() -> None:
    found = prunings(PLAN, OPTIMUM)
    assert found and len(set(found)) == len(found)
    for t in found:
        assert PLAN.derivation(t) is not None
        assert t.size() < OPTIMUM.size()
    # unwrapping the guard leaves the plain ordered plan, one of them
    plain = parse("? ( (task_done) -> ( [localise] [up] [tuck] [move_pick0] [down] [pick] "
                  "[move_place] [place] ) )")
    assert plain in found


def test_the_idle_reference_is_the_do_nothing_trees_reward() -> None:
    sc = as_scenario("pickplace-1")
    sc = sc.with_learning(sc.learning.replace(max_evaluations=30, rounds=1,
                                              samples_per_round=30,
                                              improvement_reference="idle"))
    learner = Learner(sc, runtime="fast")
    learner.run()
    idle = sc.task.episode(sc.task.idle_tree, 0).reward  # type: ignore[attr-defined]
    assert learner.reference == pytest.approx(idle) and idle < -800  # doing nothing costs


def test_the_idle_reference_needs_a_task_that_declares_one() -> None:
    text = ("name: m\ntask: multiplication\nlearning: {improvement_reference: idle, "
            "max_evaluations: 10, rounds: 1, samples_per_round: 10}\n")
    learner = Learner(scenario_from_text(text, "m.yaml"))
    with pytest.raises(UserInputError, match="declares its do-nothing tree"):
        learner.run()


def test_random_trees_of_table_i_are_parsed_back_unchanged() -> None:
    """The derivation's bounds (first/last terminals, alphabets, longest words) skip only
    what cannot match: every random Table I tree is still derived."""
    g = make_grammar("structured", MULT.groups, None)
    rng = np.random.default_rng(3)
    for _ in range(50):
        assert g.derivation(random_tree(g, rng)) is not None
    assert g._parser is not None and math.isinf(g._parser.longest["<s+>"])


def test_shifts_move_one_node_and_stay_in_the_grammar() -> None:
    stuck = parse("? ( (task_done) -> ( ? ( (have_block) -> ( [localise] [up] [tuck] "
                  "[move_pick0] ) ) [down] [pick] [up] [move_place] [place] ) )")
    found = shifts(PLAN, stuck)
    assert found and all(t.size() == stuck.size() and t != stuck for t in found)
    assert all(PLAN.derivation(t) is not None for t in found)
    # the step out of the guarded block, in front of it: towards the optimum
    out = parse("? ( (task_done) -> ( [localise] ? ( (have_block) -> ( [up] [tuck] "
                "[move_pick0] ) ) [down] [pick] [up] [move_place] [place] ) )")
    assert out in found
    # and never out of order: [up] before [localise] is not derived
    assert parse(str(out).replace("[localise] ? ( (have_block) -> ( [up]",
                                  "? ( (have_block) -> ( [up] [localise]")) not in found


def test_normalized_is_the_share_of_the_way_from_the_floor_to_the_manual_design() -> None:
    from bt_search.evaluation.stats import ratio

    assert ratio(6.0, 3.0) == 2.0 and ratio(6.0, 0.0) is None  # the paper's: f / manual
    # a cost: floor -912 (doing nothing), manual -15.5; by hand
    assert ratio(-15.5, -15.5, -912.0) == 1.0
    assert ratio(-912.0, -15.5, -912.0) == 0.0
    assert ratio(-742.0, -15.5, -912.0) == pytest.approx(170.0 / 896.5)
    assert ratio(-15.0, -15.5, -912.0) == pytest.approx(897.0 / 896.5)  # better than manual
    assert ratio(-5.0, -912.0, -912.0) is None


def test_evaluate_normalizes_a_cost_from_the_do_nothing_floor() -> None:
    from bt_search import api

    optimum = api.evaluate("pickplace-1", OPTIMUM)
    assert optimum.normalized is not None and 1.0 < optimum.normalized < 1.001
    idle = api.evaluate("pickplace-1", parse("(task_done)"))
    assert idle.normalized == 0.0
    counts = api.evaluate("marine", parse("? ( -> ( [coverage] ) )"), episodes=2)
    assert counts.manual_mean is not None  # no do-nothing tree: the paper's ratio, as before
    assert counts.normalized == counts.mean / counts.manual_mean


def test_the_climb_with_node_edits_leaves_a_local_optimum_of_whole_subtree_moves() -> None:
    """A plan with two guards that only cost length (-19.03, found by a learn): inserting
    or removing whole subtrees finds nothing better; one-node edits inside it do."""
    from functools import partial

    from bt_search.evaluation.evaluator import Evaluator
    from bt_search.search.climb import climb
    from bt_search.search.subtree_moves import node_edits

    ev = Evaluator("pickplace", {"scenario": 1}, [0])
    guarded = ("? ( (task_done) -> ( ? ( (have_block) -> ( [localise] [up] [tuck] "
               "[move_pick0] ) ) ? ( (have_block) -> ( [down] [pick] ) ) [up] "
               "? ( (task_done) -> ( [move_place] [down] [place] ) ) ) )")
    start = ev.evaluate(guarded)
    spent = lambda: ev.distinct  # noqa: E731
    plain = climb(start, [], ev.evaluate_many, np.random.default_rng(0), budget=500,
                  spent=spent)
    assert plain.best_tree == guarded and plain.local_optimum
    edited = climb(start, [], ev.evaluate_many, np.random.default_rng(0), budget=500,
                   spent=spent, edits=partial(node_edits, PLAN))
    assert edited.best_reward > start.reward + 1.0  # a guard less at least
    assert PLAN.derivation(parse(edited.best_tree)) is not None


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), which=st.sampled_from(["plan", "table-i", "plain"]))
def test_shift_texts_are_the_shifted_trees_in_order(seed: int, which: str) -> None:
    """The SA move reads the token-list version; it must be the tree version exactly (the
    same list, the same order), so that a run does not depend on which one made it."""
    from bt_search.search.subtree_moves import shifted, shifted_texts

    g = {"plan": PLAN, "table-i": make_grammar("structured", MULT.groups, None),
         "plain": make_grammar("no_structure", (FETCH, DELIVER), None)}[which]
    tree = random_tree(g, np.random.default_rng(seed))
    assert shifted_texts(tree) == [str(t) for t in shifted(tree)]


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), which=st.sampled_from(["plan", "table-i"]))
def test_a_growth_is_undone_by_a_pruning(seed: int, which: str) -> None:
    """Every growth (a leaf put in, or a node wrapped in a guarded block) is a tree one
    pruning takes back to where it came from, and the two lists never hold the tree
    itself: growing is pruning's inverse."""
    from bt_search.search.subtree_moves import growths, pruned

    g = {"plan": PLAN, "table-i": make_grammar("structured", MULT.groups, None)}[which]
    tree = random_tree(g, np.random.default_rng(seed))
    grown = growths(g)(tree)
    assert grown and str(tree) not in grown
    for text in np.random.default_rng(seed).permutation(grown)[:40]:
        bigger = parse(str(text))
        assert bigger.size() > tree.size()
        assert tree in pruned(bigger), text


def test_the_growths_a_plan_is_missing_include_its_missing_step() -> None:
    """The optimum without its [pick]: one growth the grammar derives puts it back, and
    an out-of-order one ([pick] before [down]) is not derived."""
    from bt_search.search.subtree_moves import growths

    short = parse(str(OPTIMUM).replace(" [pick]", ""))
    derived = [t for t in growths(PLAN)(short) if PLAN.derivation(parse(t)) is not None]
    assert str(OPTIMUM) in derived
    assert str(OPTIMUM).replace("[down] [pick]", "[pick] [down]") not in derived


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_a_fresh_subtree_is_derived_and_leaves_the_others_in_order(seed: int) -> None:
    """The fresh-subtree move puts one new level-1 subtree among the state's (the others
    kept, in their order), and the grammar derives the result; it applies to most states
    (not where the grammar derives no tree with one more subtree there: a tree at the
    grammar's length bound, which hypothesis found, takes none)."""
    from bt_search.grammar.words import word_tokens
    from bt_search.search.annealing import state_of, state_text
    from bt_search.search.inner_moves import fresh_move

    rng = np.random.default_rng(seed)
    tree = random_tree(PLAN, rng)
    assume(len(word_tokens(str(tree))) <= PLAN.max_length - 10)
    state = state_of(str(tree), None)
    move = fresh_move(PLAN, None)
    out = next((o for o in (move(state, [], rng) for _ in range(5)) if o is not None), None)
    assert out is not None and len(out) == len(state) + 1
    assert PLAN.derivation(parse(state_text(out, None))) is not None
    assert any(out[:k] + out[k + 1:] == state for k in range(len(out)))


def test_sa_draws_only_the_inner_moves_the_scenario_lists() -> None:
    """``sa_inner_moves: [prune]`` with every move inside the grammar: each move SA makes
    makes the tree smaller (a node pruned or a block unwrapped); with growths only, larger."""
    from bt_search.grammar.rollout import DEFAULT_ROLLOUT
    from bt_search.search.annealing import state_of, state_text
    from bt_search.search.inner_moves import sa_moves

    start = OPTIMUM
    state = state_of(str(start), None)
    rng = np.random.default_rng(0)
    for inner, sign in ((("prune",), -1), (("grow",), 1)):
        (move,) = sa_moves(PLAN, None, DEFAULT_ROLLOUT, 1.0, inner)
        sizes = {parse(state_text(out, None)).size() - start.size()
                 for out in (move(state, [], rng) for _ in range(30)) if out is not None}
        assert sizes and {int(np.sign(d)) for d in sizes} == {sign}


@pytest.mark.parametrize("key, value, says", [
    ("sa_inner_moves", "[regrow, cut]",
     "expected a non-empty list of regrow, prune, shift, grow, fresh"),
    ("sa_inner_moves", "[]", "expected a non-empty list"),
    ("sa_inner_moves", "prune", "expected a non-empty list"),
    ("sa_inner_moves", "[prune, prune]", "a move is listed twice"),
    ("sa_start", "worst", ".*best.*since_reset"),
])
def test_a_bad_sa_setting_is_one_clear_error(key: str, value: str, says: str) -> None:
    text = f"name: m\ntask: multiplication\nlearning: {{{key}: {value}}}\n"
    with pytest.raises(UserInputError, match=rf"m\.yaml: learning\.{key}: " + says):
        scenario_from_text(text, "m.yaml")


def test_twice_makes_two_moves_in_a_row() -> None:
    """``twice`` over prunings alone: every result is a pruning of a pruning of the state."""
    from bt_search.search.annealing import state_of, state_text
    from bt_search.search.inner_moves import edit_move, twice_move
    from bt_search.search.subtree_moves import pruned_texts

    state = state_of(str(OPTIMUM), None)
    once = {str(t) for t in prunings(PLAN, OPTIMUM)}
    twice_over = {str(u) for t in prunings(PLAN, OPTIMUM) for u in prunings(PLAN, t)}
    assert twice_over - once  # two prunings reach trees one does not
    move = twice_move([edit_move(PLAN, None, pruned_texts)])
    rng = np.random.default_rng(1)
    outs = {state_text(o, None) for o in (move(state, [], rng) for _ in range(40))
            if o is not None}
    assert outs and outs <= twice_over


def _sa_starts(monkeypatch: pytest.MonkeyPatch, sa_start: str) -> list[tuple[float, float]]:
    """(SA's start reward, the best reward so far) at each SA round of a multiplication learn
    whose retained set is cleared after every round without progress."""
    import bt_search.search.learner as learner_module

    seen: list[tuple[float, float]] = []
    real = learner_module.anneal
    box: list[Learner] = []

    def spy(subs: object, reward: float, *args: object, **kwargs: object) -> object:
        seen.append((reward, box[0].best_reward))
        return real(subs, reward, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(learner_module, "anneal", spy)
    sc = as_scenario("multiplication").with_seed(1)
    sc = sc.with_learning(sc.learning.replace(
        max_evaluations=3000, rounds=1000, samples_per_round=100, initial_mcdags_rounds=2,
        sa_iterations=100, sa_patience=20, shortcut_reset=1, climb_literals=0,
        sa_start=sa_start))
    box.append(Learner(sc))
    box[0].run()
    return seen


def test_sa_starts_from_the_best_or_from_the_best_since_the_last_reset(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """``sa_start: best`` (the paper's) starts every SA round at the best tree so far;
    ``since_reset`` at the best since the retained set was last cleared, below the best
    after a reset."""
    best = _sa_starts(monkeypatch, "best")
    assert best and all(start == top for start, top in best)
    since = _sa_starts(monkeypatch, "since_reset")
    assert since and all(start <= top for start, top in since)
    assert any(start < top for start, top in since)
