"""MCDAGS and MCTS over the grammar: DAG invariants, statistics, transpositions, backward
edges, exhaustion and resolved prefixes."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pytest

from bt_search.evaluation.evaluator import Evaluation, Evaluator
from bt_search.grammar.core import Grammar, make_grammar
from bt_search.grammar.rollout import complete
from bt_search.grammar.words import leading_items
from bt_search.search.batches import run_batches
from bt_search.search.dag import Node, reachable
from bt_search.search.mcdags import DagSearch, root_children
from bt_search.tasks.multiplication import MultiplicationTask
from bt_search.tree.model import parse

MULT = MultiplicationTask()


def grammar(shortcuts: tuple[str, ...] = ()) -> Grammar:
    g = make_grammar("structured", MULT.groups, None)
    return g.with_shortcuts([parse(s) for s in shortcuts]) if shortcuts else g


def evaluator() -> Evaluator:
    return Evaluator("multiplication", {}, [0])


def search(seed: int = 0, samples: int = 300, **kw: object) -> DagSearch:
    s = DagSearch(grammar(("-> ( (0) [0] )", "-> ( [1] )")), np.random.default_rng(seed),
                  **kw)  # type: ignore[arg-type]
    s.run(samples, evaluator().evaluate_many)
    return s


def descendants(node: Node) -> list[Node]:
    return reachable(node, "children")


def is_acyclic(nodes: list[Node]) -> bool:
    state: dict[int, int] = {}

    def visit(n: Node) -> bool:
        stack = [(n, iter(n.children))]
        state[id(n)] = 1
        while stack:
            node, it = stack[-1]
            child = next(it, None)
            if child is None:
                state[id(node)] = 2
                stack.pop()
            elif state.get(id(child)) == 1:
                return False
            elif id(child) not in state:
                state[id(child)] = 1
                stack.append((child, iter(child.children)))
        return True

    return all(visit(n) for n in nodes if id(n) not in state)


@pytest.mark.parametrize("backprop", ["selection-path", "all-ancestors"])
def test_dag_invariants(backprop: str) -> None:
    s = search(backprop=backprop)
    g = s.grammar
    words = [n.word for n in s.dag.all_nodes]
    assert len(words) == len(set(words)), "MCDAGS keeps one node per word"
    assert is_acyclic(s.dag.all_nodes)
    for parent in s.dag.all_nodes:
        for child in parent.children:
            assert parent in child.parents
            assert any(g.apply(parent.word, i, p) == child.word
                       for i, p in g.applications(parent.word)), "an edge is one production"
    assert s.dag.root.visits == s.samples == len(s.dag.rewards)
    for n in s.dag.all_nodes:
        below = {rid for d in descendants(n) for rid in d.made}
        assert n.rollouts == below, "a node counts exactly the rollouts in its sub-DAG"
        assert n.value_n == len(below)
        assert n.value_sum == pytest.approx(sum(s.dag.rewards[k] for k in below))
        if backprop == "all-ancestors":
            assert n.visits == n.value_n
        else:
            assert n.visits <= n.value_n


def test_visits_follow_the_selection_path_only() -> None:
    s = search(backprop="selection-path", samples=400)
    # with transpositions some node has rollouts below it that were selected through
    # another parent: its value counts them, its visits do not
    assert any(n.visits < n.value_n for n in s.dag.all_nodes)


def test_a_transposition_merges_two_derivation_orders() -> None:
    s = search(samples=400)
    merged = [n for n in s.dag.all_nodes if len(n.parents) >= 2]
    assert merged
    g = s.grammar
    orders = 0
    for n in merged:
        positions = set()
        for p in n.parents:
            for i, prod in g.applications(p.word):
                if g.apply(p.word, i, prod) == n.word:
                    positions.add((p.word, i, prod.index))
        if len({w for w, _, _ in positions}) >= 2:
            orders += 1
    assert orders > 0, "some node is reached by applying productions in different orders"


def test_mcts_mode_never_merges() -> None:
    s = search(transpositions=False, samples=400)
    assert all(len(n.parents) <= 1 for n in s.dag.all_nodes)
    words = [n.word for n in s.dag.all_nodes]
    assert len(words) > len(set(words)), "identical words reached by different paths stay apart"
    assert s.dag.connections == 0


def test_backward_edges_connect_a_new_node_to_known_ancestors() -> None:
    g = grammar()
    s = DagSearch(g, np.random.default_rng(0))
    top = s.dag.new_node(("?", "(", "<s>", "<s+>", ")"), 1)
    s.dag.link(s.dag.root, top)
    target = s.dag.new_node(("?", "(", "->", "(", "<A|0>", ")", "<s+>", ")"), 5)
    s.add_backward_edges(target)
    middle = ("?", "(", "<sg|0>", "<s+>", ")")
    assert [p.word for p in target.parents] == [middle]
    assert top in target.parents[0].parents
    # edges found backwards are ordinary production applications
    for parent in (target.parents[0], top):
        for child in parent.children:
            assert any(g.apply(parent.word, i, p) == child.word
                       for i, p in g.applications(parent.word))


def test_backward_edges_carry_the_statistics_of_what_they_connect() -> None:
    s = search(samples=300)
    for n in s.dag.all_nodes:
        for p in n.parents:
            assert n.rollouts <= p.rollouts


def test_same_seed_same_search_another_seed_another() -> None:
    def texts(seed: int) -> list[str]:
        out: list[str] = []
        ev = evaluator()

        def evaluate(batch: list[str]) -> list:
            out.extend(batch)
            return ev.evaluate_many(batch)

        s = DagSearch(grammar(("-> ( (0) [0] )",)), np.random.default_rng(seed))
        s.run(200, evaluate)  # type: ignore[arg-type]
        return out

    first = texts(7)
    assert len(first) > 50 and len(set(first)) > 50  # a search, not a constant
    assert texts(7) == first
    assert texts(8) != first  # the seed drives the search


def test_an_exhausted_dag_stops_early() -> None:
    from bt_search.grammar.groups import Group

    tiny = Grammar.structured((Group("g", ("a", "b")),), None, max_length=12)
    s = DagSearch(tiny, np.random.default_rng(0))
    ev = Evaluator("multiplication", {"actions": [0, 1], "conditions": [0]}, [0])

    def evaluate(texts: list[str]) -> list:
        return ev.evaluate_many([t.replace("[a]", "[0]").replace("[b]", "[1]") for t in texts])

    s.run(100_000, evaluate)  # type: ignore[arg-type]
    assert s.dag.root.exhausted
    assert s.samples < 100_000


def test_leading_items_and_root_children() -> None:
    z = "{-> ( [1] )}"
    word = ("?", "(", "->", "(", "(0)", "[0]", ")", z, "<s>", "<s+>", ")")
    assert leading_items(word) == ["-> ( (0) [0] )", z]
    partial = ("?", "(", "->", "(", "<l1|0>", "[0]", ")", z, "<s+>", ")")
    assert leading_items(partial) == []
    assert leading_items(("<S>",)) == []
    assert root_children("? ( -> ( (0) [0] ) -> ( ? ( [1] [2] ) ) -> ( [3] ) )") == 3


def test_a_decided_prefix_is_resolved_and_never_sampled_again() -> None:
    # a first subtree that always runs an action decides every tick: whatever follows it
    # is never ticked, so one rollout settles the node and everything that extends it
    s = DagSearch(grammar(("-> ( [1] )", "-> ( (0) [0] )")), np.random.default_rng(1))
    s.run(400, evaluator().evaluate_many)
    catch_all = ("?", "(", "{-> ( [1] )}")
    below = [n for n in s.dag.all_nodes if n.word[:3] == catch_all]
    assert below
    assert all(n.exhausted for n in below)
    assert sum(len(n.made) for n in below) <= 2
    assert ("?", ("{-> ( [1] )}",)) in s.resolved


SEQUENCE_FIRST = ("->", "(", "->", "(", "(0)", "[1]", ")")


def test_a_resolved_prefix_holds_under_its_own_root_kind_only() -> None:
    # under a sequence root, -> ( (0) [1] ) fails or runs [1]: nothing after it is ticked;
    # under a fallback root its failure passes the tick on to what follows
    g = make_grammar("no_structure", MULT.groups, None)
    s = DagSearch(g, np.random.default_rng(0))
    ev = evaluator().evaluate_many(["-> ( -> ( (0) [1] ) [2] )"])[0]
    assert root_children(ev.reconstructed) == 1
    assert s.resolve_from((*SEQUENCE_FIRST, "<r>", ")"), ev.reconstructed, ev.reward)
    fallback = ("?", *SEQUENCE_FIRST[1:], "<r>", ")")
    assert s.resolved_by(fallback) is None
    assert s.resolved_by((*SEQUENCE_FIRST, "<l>", "<r>", ")")) == ("->", ("-> ( (0) [1] )",))
    rewards = [e.reward for e in evaluator().evaluate_many(
        ["? ( -> ( (0) [1] ) [2] )", "? ( -> ( (0) [1] ) [0] )"])]
    assert rewards == [0.125, 0.0], "the fallback-rooted completions differ"


def test_no_node_is_exhausted_by_a_prefix_that_does_not_decide_it() -> None:
    # a node that extends a resolved prefix is never sampled: each of its completions must
    # tick nothing past the prefix and score the prefix's reward (No Structure: both root
    # kinds occur; keyed on the items alone, 6 nodes of this search break this)
    g = make_grammar("no_structure", MULT.groups, None)
    s = DagSearch(g, np.random.default_rng(2), uct_c=0.5)
    ev = evaluator()
    s.run(500, ev.evaluate_many)
    rng = np.random.default_rng(0)
    settled = wrong = 0
    for node in s.dag.all_nodes:
        prefix = s.resolved_by(node.word)
        if node.terminal or prefix is None:
            continue
        settled += 1
        texts = [g.to_text(complete(g, node.word, rng)) for _ in range(4)]
        if any(e.reward != s.resolved[prefix] or root_children(e.reconstructed) > len(prefix[1])
               for e in ev.evaluate_many(texts)):
            wrong += 1
    assert settled > 50
    assert wrong == 0


def test_the_batch_loop_asks_for_what_is_left_and_stops_when_the_budget_does() -> None:
    asked: list[int] = []
    updated: list[tuple[int, float]] = []

    def propose(k: int) -> list[int]:
        asked.append(k)
        return list(range(k))

    room = [7]  # evaluations left in the budget

    def evaluate(texts: Sequence[str]) -> list[Evaluation]:
        out = [Evaluation(t, 1.0, (1.0,), t) for t in texts[:room[0]]]
        room[0] -= len(out)
        return out

    done = run_batches(10, 3, propose, str, evaluate, lambda p, ev: updated.append((p, ev.reward)))
    assert asked == [3, 3, 3]  # 7 evaluations were left: the third batch got one
    assert done == 7 and [p for p, _ in updated] == [0, 1, 2, 0, 1, 2, 0]
    assert run_batches(5, 2, lambda k: [], str, evaluate, lambda p, ev: None) == 0
    asked.clear()
    assert run_batches(5, 2, propose, str, lambda texts: [Evaluation(t, 0.0, (0.0,), t)
                                                          for t in texts],
                       lambda p, ev: None) == 5
    assert asked == [2, 2, 1]


def fan(search: DagSearch, stats: Sequence[tuple[float, int]]) -> list[Node]:
    """Children of the root with the given (mean, visits), the root visited by them all."""
    dag = search.dag
    kids = []
    for k, (mean, visits) in enumerate(stats):
        child = dag.new_node(("?", "(", f"[{k}]", ")"), 1)
        dag.link(dag.root, child)
        child.value_sum, child.value_n, child.visits = mean * visits, visits, visits
        kids.append(child)
    dag.root.visits = sum(v for _, v in stats)
    dag.root.untried = []
    search.low, search.high = min(m for m, _ in stats), max(m for m, _ in stats)
    return kids


def test_the_authors_uct_breaks_ties_with_the_search_generator() -> None:
    picks = []
    for seed in (0, 0, 1):
        s = DagSearch(grammar(), np.random.default_rng(seed), selection="authors")
        kids = fan(s, [(0.5, 3), (0.5, 3)])
        picks.append([kids.index(s.best_child(s.dag.root)) for _ in range(200)])  # type: ignore[arg-type]
    assert picks[0] == picks[1], "the same seed breaks ties the same way"
    assert picks[0] != picks[2]
    assert 60 < sum(picks[0]) < 140, "u ~ U(0, 1) breaks an exact tie either way"
    normalized = DagSearch(grammar(), np.random.default_rng(0))
    kids = fan(normalized, [(0.5, 3), (0.5, 3)])
    assert {kids.index(normalized.best_child(normalized.dag.root))  # type: ignore[arg-type]
            for _ in range(50)} == {0}


def test_the_two_uct_rules_weigh_exploration_differently() -> None:
    # N = 5: normalized (c = 0.5) takes the better mean, 1.0 + 0.5 sqrt(ln 5 / 4) = 1.32
    # against 0.0 + 0.5 sqrt(ln 5) = 0.63; the authors' (c = 1.0, raw means) take the less
    # visited one, 0.2 + sqrt(2 ln 5 / (1 + u)) >= 1.47 against 0.5 + sqrt(2 ln 5 / (4 + u))
    # <= 1.40
    for selection, expected in (("normalized", 0), ("authors", 1)):
        s = DagSearch(grammar(), np.random.default_rng(0), selection=selection)
        kids = fan(s, [(0.5, 4), (0.2, 1)])
        assert s.uct_c == {"normalized": 0.5, "authors": 1.0}[selection]
        assert all(s.best_child(s.dag.root) is kids[expected] for _ in range(20))
    with pytest.raises(ValueError, match="normalized, authors"):
        DagSearch(grammar(), np.random.default_rng(0), selection="ucb")
