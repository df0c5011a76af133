"""Genetic programming (methods ``gp`` and ``gp-structured``): the operators keep trees valid
and do what they say, selection prefers the fitter, populations hold no duplicates, and the
learner's harness (determinism, resume, exact budget, CLI) holds for GP as for the others."""

from __future__ import annotations

import itertools
import json
import os
import pathlib
import statistics
import subprocess
import sys
from collections import Counter
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bt_search import StopSwitch, learn, resume
from bt_search.errors import UserInputError
from bt_search.evaluation.evaluator import Evaluation
from bt_search.grammar.core import make_grammar
from bt_search.grammar.groups import Group
from bt_search.grammar.rollout import DEFAULT_ROLLOUT
from bt_search.search.gp import GeneticSearch, GpParameters, elites, knockout_tournament
from bt_search.search.gp_methods import free_operators
from bt_search.search.gp_operators import (
    Alphabet,
    add_gene,
    crossover,
    delete_gene,
    genes,
    length,
    mutate,
    random_tree,
    replace,
    replace_gene,
    symbols,
)
from bt_search.search.gp_structured import StructuredOperators
from bt_search.tree.model import MAX_DEPTH, Kind, Tree, parse

ROOT = pathlib.Path(__file__).resolve().parents[2]
MULT = str(ROOT / "scenarios" / "multiplication.yaml")
ALPHABETS = [Alphabet(("0", "1", "2"), ("a", "b"), True, 160),
             Alphabet(("x",), ("c",), False, 20),
             Alphabet(("0", "1", "2", "3"), (), True, 12),
             Alphabet(tuple("0123456"), ("0", "1", "2", "3"), True, 8)]


def check_tree(tree: Tree, alphabet: Alphabet) -> None:
    """The rules of a valid GP tree, written out independently of ``is_valid``."""
    assert parse(str(tree)) == tree
    assert tree.depth() <= MAX_DEPTH
    assert len(str(tree).split()) <= alphabet.max_length  # grammar symbols = text tokens
    assert tree.kind in (Kind.FALLBACK, Kind.SEQUENCE, Kind.ACTION)
    for _, node in tree.nodes():
        if node.kind is Kind.NOT:
            assert [c.kind for c in node.children] == [Kind.CONDITION]
            assert alphabet.negation
        elif node.kind.is_composite:
            kinds = [c.kind for c in node.children]
            assert kinds, "empty control node"
            assert node.kind not in kinds
            assert kinds[-1] not in (Kind.CONDITION, Kind.NOT)
            texts = [str(c) for c in node.children]
            assert all(not (a == b and k in (Kind.CONDITION, Kind.NOT))
                       for a, b, k in zip(texts, texts[1:], kinds, strict=False))
        elif node.kind is Kind.ACTION:
            assert node.name in alphabet.actions
        else:
            assert node.name in alphabet.conditions


def leaves(tree: Tree) -> Counter[str]:
    """The leaf genes (actions and literals) with their counts."""
    return Counter(str(tree.at(p)) for p in genes(tree) if not tree.at(p).kind.is_composite)


parents = st.tuples(st.sampled_from(range(len(ALPHABETS))), st.integers(1, 14),
                    st.integers(1, 14), st.integers(0, 2**32 - 1))


@settings(max_examples=150, deadline=None)
@given(parents)
def test_children_are_valid_trees_within_the_limits(case: tuple[int, int, int, int]) -> None:
    which, n1, n2, seed = case
    alphabet = ALPHABETS[which]
    rng = np.random.default_rng(seed)
    a, b = random_tree(alphabet, n1, rng), random_tree(alphabet, n2, rng)
    for parent in (a, b):
        check_tree(parent, alphabet)
    pair = crossover(a, b, alphabet, rng)
    if pair is not None:
        for child in pair:
            check_tree(child, alphabet)
        assert length(pair[0]) + length(pair[1]) == length(a) + length(b)
        exchanged = {(pa, pb) for pa in genes(a) for pb in genes(b)
                     if replace(a, pa, b.at(pb)) == pair[0]
                     and replace(b, pb, a.at(pa)) == pair[1]}
        assert exchanged, "the children are not the parents with one subtree exchanged"
    for _ in range(3):
        child = mutate(a, alphabet, rng, 0.5, 0.2)
        if child is not None:
            check_tree(child, alphabet)
            assert child != a


def test_random_individuals_have_the_asked_length() -> None:
    rng = np.random.default_rng(0)
    alphabet = ALPHABETS[0]
    for n in (1, 2, 4, 9):
        trees = [random_tree(alphabet, n, rng) for _ in range(50)]
        assert {length(t) for t in trees} == {n}
    assert len({str(random_tree(alphabet, 4, rng)) for _ in range(100)}) > 30
    # a negated condition is one gene, as a condition is
    assert length(parse("-> ( ! ( (a) ) [0] )")) == 3 == length(parse("-> ( (a) [0] )"))
    assert symbols(parse("-> ( ! ( (a) ) [0] )")) == 8


def test_each_mutation_does_what_it_says() -> None:
    alphabet = ALPHABETS[0]
    rng = np.random.default_rng(1)
    for _ in range(300):
        tree = random_tree(alphabet, int(rng.integers(2, 10)), rng)
        deleted = delete_gene(tree, alphabet, rng)
        if deleted is not None:
            assert length(deleted) < length(tree)
            assert not leaves(deleted) - leaves(tree)  # only removes
        added = add_gene(tree, alphabet, rng)
        assert added is not None
        grown = length(added) - length(tree)
        assert grown in (1, 3)  # a leaf, or a composite holding a literal and an action
        assert not leaves(tree) - leaves(added)  # only adds
        changed = replace_gene(tree, alphabet, rng)
        assert changed is not None and changed != tree
        removed, new = leaves(tree) - leaves(changed), leaves(changed) - leaves(tree)
        if not removed and not new:  # a composite changed kind (absorbing any of that kind)
            assert length(changed) <= length(tree)
        elif removed:  # a leaf changed for another
            assert sum(removed.values()) == sum(new.values()) == 1
            assert length(changed) == length(tree)
        else:  # a leaf became a composite holding it and a new leaf
            assert sum(new.values()) == 1 and length(changed) == length(tree) + 2
    # a one-action tree: nothing to delete, an addition wraps it
    single = parse("[0]")
    assert delete_gene(single, alphabet, rng) is None
    wrapped = add_gene(single, alphabet, rng)
    assert wrapped is not None and wrapped.children[-1] == single


def test_the_mutation_kinds_come_in_the_given_proportions() -> None:
    alphabet = ALPHABETS[0]
    rng = np.random.default_rng(2)
    tree = parse("? ( -> ( (a) [0] ) -> ( (b) [1] ) [2] )")
    grew = shrank = 0
    for _ in range(2000):
        child = mutate(tree, alphabet, rng, 0.5, 0.2)
        assert child is not None
        grew += length(child) > length(tree)
        shrank += length(child) < length(tree)
    # expected: additions (0.5) and replacements of a leaf (6 of 9 genes) by a composite
    # (half of them): 0.5 + 0.3 * 6/9 * 0.5 = 0.6 grow; deletions (0.2) and replacements of
    # a composite (3 of 9), which absorbs its children or parent: 0.2 + 0.3 * 3/9 = 0.3 shrink
    assert 0.55 < grew / 2000 < 0.7
    assert 0.24 < shrank / 2000 < 0.36


def test_tournament_prefers_the_fitter() -> None:
    rng = np.random.default_rng(3)
    fitness = [float(i % 7) + i / 100 for i in range(30)]
    best = max(range(30), key=lambda i: fitness[i])
    means = []
    for n in (1, 3, 12, 18):
        for _ in range(100):
            won = knockout_tournament(fitness, n, rng)
            assert len(won) == len(set(won)) == n
            assert best in won  # the fittest never loses a match
            means.append(statistics.mean(fitness[i] for i in won))
    assert statistics.mean(means) > statistics.mean(fitness) + 0.5
    assert sorted(knockout_tournament(fitness, 40, rng)) == list(range(30))
    assert elites([0.5, 0.9, 0.9, 0.1], 2) == [1, 2]


def fake_evaluate(texts: Sequence[str]) -> list[Evaluation]:
    """A fitness rewarding conditions before actions (deterministic, text only)."""
    out = []
    for t in texts:
        tokens = t.split()
        r = sum(1 for x, y in itertools.pairwise(tokens)
                if x.startswith("(") and x != "(" and y.startswith("[")) / (1 + len(tokens))
        out.append(Evaluation(t, r, (r,), t))
    return out


def test_populations_hold_no_identical_individuals() -> None:
    params = GpParameters()
    alphabet = ALPHABETS[0]
    grammar = make_grammar("structured", (Group("g", ("0", "1"), ("a", "b")),), None)
    for ops in (free_operators(alphabet, params),
                StructuredOperators(grammar, DEFAULT_ROLLOUT, 0.5, 0.2).operators()):
        gp = GeneticSearch(ops, params, np.random.default_rng(4))
        for _ in range(15):
            before = set(gp.population)
            asked, got = gp.step(fake_evaluate, 8)
            assert asked == got > 0
            assert len(gp.population) == params.population
            assert len(set(gp.population)) == len(gp.population)
            assert len(gp.fitness) == len(gp.population)
            if before:
                assert asked > 50  # 24 crossover and up to 72 mutation children, all new
        assert gp.best_reward == max(gp.fitness) > 0  # an elite keeps the best


def test_structured_operators_keep_table_i_subtrees() -> None:
    groups = (Group("g1", ("0", "1"), ("a", "b")), Group("g2", ("2",), ("c",)),
              Group("g3", ("3",)))
    grammar = make_grammar("structured", groups, "3")
    ops = StructuredOperators(grammar, DEFAULT_ROLLOUT, 0.5, 0.2)
    rng = np.random.default_rng(5)
    population = [ops.initial(rng) for _ in range(20)]
    pool = {str(z) for t in population for z in ops.state(t)}
    for _ in range(200):
        a, b = (population[int(k)] for k in rng.choice(20, 2, replace=False))
        pair = ops.crossover(a, b, rng)
        assert pair is not None
        sa, sb, ca, cb = (ops.state(t) for t in (a, b, *pair))
        assert len(ca) + len(cb) == len(sa) + len(sb) and len(ca) == len(sa)
        assert Counter(map(str, ca + cb)) == Counter(map(str, sa + sb))
        child = ops.mutate(a, rng)
        assert child is not None and child != a
        population.append(child)
        for t in (*pair, child):
            assert str(t.children[-1]) == "-> ( [3] )"  # the default subtree stays last
            assert len(ops.state(t)) >= 2
            pool |= {str(z) for z in ops.state(t)}
    # every level-1 subtree ever made is a rollout's: a sequence holding an action, all its
    # leaves from one group
    for text in pool:
        z = parse(text)
        assert z.kind is Kind.SEQUENCE and z.leaf_names(Kind.ACTION)
        names = z.leaf_names(Kind.ACTION) | z.leaf_names(Kind.CONDITION)
        assert any(names <= set(g.actions) | set(g.conditions) for g in groups)


@pytest.mark.parametrize("method", ["gp", "gp-structured"])
def test_same_seed_same_run_and_resume_gives_the_uninterrupted_answer(
        method: str, tmp_path: pathlib.Path) -> None:
    full = learn(MULT, out=tmp_path / "full", method=method, max_evaluations=400)
    again = learn(MULT, out=tmp_path / "again", method=method, max_evaluations=400)
    log = (tmp_path / "full" / "progress.jsonl").read_bytes()
    assert log == (tmp_path / "again" / "progress.jsonl").read_bytes()
    assert again.to_dict() == full.to_dict()
    other = learn(MULT, method=method, max_evaluations=400, seed=1)
    assert other.to_dict() != full.to_dict()
    stop = StopSwitch()

    def progress(record: Mapping[str, Any], total: int) -> None:
        if record["evaluation"] == 137:
            stop.request()

    part = learn(MULT, out=tmp_path / "part", method=method, max_evaluations=400,
                 progress=progress, stop=stop)
    assert part.stopped == "interrupted" and part.evaluations == 137
    resumed = resume(tmp_path / "part")
    assert (tmp_path / "part" / "progress.jsonl").read_bytes() == log
    assert (json.loads((tmp_path / "part" / "best.json").read_text())
            == json.loads((tmp_path / "full" / "best.json").read_text()))
    assert resumed.to_dict() == full.to_dict()


@pytest.mark.parametrize("method", ["gp", "gp-structured"])
def test_the_budget_of_distinct_evaluations_is_honoured_exactly(
        method: str, tmp_path: pathlib.Path) -> None:
    result = learn(MULT, out=tmp_path / "run", method=method, max_evaluations=777,
                   batch_size=5)
    lines = (tmp_path / "run" / "progress.jsonl").read_text().splitlines()
    trees = [json.loads(line)["tree"] for line in lines]
    assert result.evaluations == 777 == len(trees) == len(set(trees))
    assert result.stopped == "budget"
    assert all(json.loads(line)["phase"] == method for line in lines)


def test_gp_beats_random_search_on_multiplication() -> None:
    seeds = (1, 2, 3)
    gp = [learn(MULT, method="gp", max_evaluations=5000, seed=s).reward for s in seeds]
    rnd = [learn(MULT, method="random", max_evaluations=5000, seed=s).reward for s in seeds]
    assert min(gp) > statistics.median(rnd), (gp, rnd)


@pytest.mark.parametrize(("key", "value", "message"), [
    ("gp_population", 1, "learning.gp_population: expected"),
    ("gp_crossover", 1.5, "learning.gp_crossover: expected"),
    ("gp_elite_fraction", -0.1, "learning.gp_elite_fraction: expected"),
    ("gp_mutation_delete", 0.6, "learning.gp_mutation_delete: expected at most 1 - "
                                "gp_mutation_add = 0.5, got 0.6"),
    ("gp_initial_length", 0, "learning.gp_initial_length: expected"),
])
def test_bad_gp_settings_name_the_key(key: str, value: object, message: str) -> None:
    with pytest.raises(UserInputError, match=message.replace(".", r"\.")) as info:
        learn(MULT, method="gp", max_evaluations=10, **{key: value})
    assert "\n" not in str(info.value)


def run_cli(*args: str, cwd: pathlib.Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bt_search", *args], capture_output=True,
                          text=True, timeout=600, check=False, cwd=cwd,
                          env=dict(os.environ, PYTHONPATH=str(ROOT)))


def test_gp_runs_end_to_end_from_the_command_line(tmp_path: pathlib.Path) -> None:
    res = run_cli("learn", MULT, "--method", "gp", "--max-evaluations", "200", "--quiet",
                  "--out", str(tmp_path / "learn"), cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert json.loads((tmp_path / "learn" / "best.json").read_text())["method"] == "gp"
    res = run_cli("experiment", MULT, "--trials", "1", "--max-evaluations", "150",
                  "--methods", "random,gp,gp-structured", "--out", str(tmp_path / "exp"),
                  "--workers", "1", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    for m in ("gp", "gp-structured"):
        assert json.loads((tmp_path / "exp" / m / "trial-0" / "best.json").read_text())[
            "evaluations"] == 150
    res = run_cli("bench", MULT, "--search", "--methods", "gp,gp-structured", "--seeds", "2",
                  "--max-evaluations", "300", "--workers", "1", "--json", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert [r["method"] for r in json.loads(res.stdout)["rows"]] == ["gp", "gp-structured"]
