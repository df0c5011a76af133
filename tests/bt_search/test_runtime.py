"""The py_trees conversion and the fast runtime: status tables, pre-emption, and a
differential test holding the fast runtime to py_trees tick for tick."""

from __future__ import annotations

import numpy as np
import pytest

from bt_search.grammar.core import VARIANTS, make_grammar
from bt_search.grammar.rollout import random_tree
from bt_search.runtime.differential import Recorder, Run, first_difference
from bt_search.runtime.leaf import LeafFactory, Status
from bt_search.runtime.runner import RUNTIMES, build_runner
from bt_search.tree.model import Kind, Tree, parse
from tests.conftest import MARINE_GROUPS

S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING


class Scripted:
    """A leaf that returns scripted statuses and logs its ticks and halts."""

    def __init__(self, name: str, log: list[tuple[str, str]], values: dict[str, Status]):
        self.name, self.log, self.values = name, log, values

    def tick(self) -> Status:
        self.log.append(("tick", self.name))
        return self.values[self.name]

    def halt(self) -> None:
        self.log.append(("halt", self.name))


def scripted(tree: Tree, runtime: str) -> tuple[object, list[tuple[str, str]], dict[str, Status]]:
    log: list[tuple[str, str]] = []
    values: dict[str, Status] = {}
    runner = build_runner(tree, lambda kind, name: Scripted(name, log, values), runtime)
    return runner, log, values


@pytest.mark.parametrize("runtime", RUNTIMES[:2])
def test_fallback_of_sequences_status_table(runtime: str) -> None:
    tree = parse("? ( -> ( (danger) [flee] ) -> ( [work] ) )")
    runner, log, v = scripted(tree, runtime)
    # tick | danger | flee | work | root | events
    # 1    | F      |  -   | R    | R    | tick danger, tick work
    # 2    | S      |  R   | -    | R    | tick danger, tick flee, halt work (pre-empted)
    # 3    | S      |  S   | -    | S    | tick danger, tick flee
    # 4    | F      |  -   | F    | F    | tick danger, tick work
    table = [
        ({"danger": F, "flee": R, "work": R}, R,
         [("tick", "danger"), ("tick", "work")]),
        ({"danger": S, "flee": R, "work": R}, R,
         [("tick", "danger"), ("tick", "flee"), ("halt", "work")]),
        ({"danger": S, "flee": S, "work": R}, S,
         [("tick", "danger"), ("tick", "flee")]),
        ({"danger": F, "flee": S, "work": F}, F,
         [("tick", "danger"), ("tick", "work")]),
    ]
    for k, (values, status, events) in enumerate(table, 1):
        v.update(values)
        log.clear()
        assert runner.tick() is status, f"tick {k}"  # type: ignore[attr-defined]
        assert log == events, f"tick {k}"


@pytest.mark.parametrize("runtime", RUNTIMES[:2])
def test_running_action_halted_when_its_guard_fails(runtime: str) -> None:
    tree = parse("? ( -> ( (mine_found) ! ( (disarmed) ) [disarm] ) -> ( [coverage] ) )")
    runner, log, v = scripted(tree, runtime)
    # tick | mine_found | disarmed | disarm | coverage | root
    # 1    | S          | F        | R      | -        | R
    # 2    | F          | -        | -      | R        | R    (disarm halted after mine_found)
    v.update(mine_found=S, disarmed=F, disarm=R, coverage=R)
    assert runner.tick() is R  # type: ignore[attr-defined]
    log.clear()
    v.update(mine_found=F)
    assert runner.tick() is R  # type: ignore[attr-defined]
    assert log == [("tick", "mine_found"), ("halt", "disarm"), ("tick", "coverage")]
    log.clear()
    runner.halt()  # type: ignore[attr-defined]
    assert log == [("halt", "coverage")]
    assert runner.activated() == frozenset(p for p, _ in tree.nodes())  # type: ignore[attr-defined]


@pytest.mark.parametrize("runtime", RUNTIMES[:2])
def test_not_decorator_inverts_and_activation_excludes_unreached(runtime: str) -> None:
    tree = parse("? ( -> ( ! ( (a) ) [x] ) -> ( [y] ) )")
    runner, _, v = scripted(tree, runtime)
    v.update(a=S, x=S, y=S)
    assert runner.tick() is S  # type: ignore[attr-defined]
    assert runner.activated() == {(), (0,), (0, 0), (0, 0, 0), (1,), (1, 0)}  # type: ignore[attr-defined]


class Random:
    """Leaves whose statuses come from a seeded script: one status per (tick, node)."""

    def __init__(self, tree: Tree, ticks: int, rng: np.random.Generator):
        self.tick_no = 0
        self.scripts: list[Status] = list(
            rng.choice(np.array([S, F, R], dtype=object), size=ticks * tree.size()))

    def factory(self, tree: Tree) -> LeafFactory:
        counter = iter([p for p, n in tree.nodes() if n.kind.is_leaf])
        outer = self

        class Leaf:
            def __init__(self, kind: Kind) -> None:
                self.path = next(counter)
                self.kind = kind

            def tick(self) -> Status:
                s = outer.scripts[(outer.tick_no * 997 + hash(self.path)) % len(outer.scripts)]
                if self.kind is Kind.CONDITION and s is R:
                    return S
                return s

            def halt(self) -> None:
                return None

        return lambda kind, name: Leaf(kind)

    def run(self, tree: Tree, runtime: str, ticks: int) -> Run:
        """The record of ``ticks`` ticks and a halt, the tick number kept in step."""
        recorder = Recorder()
        with recorder.recording():
            runner = build_runner(tree, self.factory(tree), runtime)
            for k in range(ticks):
                self.tick_no = k
                runner.tick()
            runner.halt()
        return recorder.runs[0]


def run_random(tree: Tree, runtime: str, seed: int, ticks: int) -> Run:
    return Random(tree, ticks, np.random.default_rng(seed)).run(tree, runtime, ticks)


def test_fast_runtime_matches_py_trees_on_random_grammar_trees() -> None:
    rng = np.random.default_rng(2024)
    grammars = [make_grammar(v, MARINE_GROUPS, "coverage") for v in VARIANTS]
    for k in range(1000):
        g = grammars[k % len(grammars)]
        tree = random_tree(g, rng)
        seed = int(rng.integers(2**31))
        found = first_difference(run_random(tree, "py_trees", seed, 12),
                                 run_random(tree, "fast", seed, 12))
        assert found is None, f"tree {k}: {tree}: fast vs py_trees, {found}"


@pytest.mark.parametrize("text", ["[a]", "(c)", "! ( (c) )", "-> ( [a] [b] )",
                                  "? ( -> ( (c) [a] ) [b] [d] )",
                                  "-> ( ? ( (c) [a] ) ! ( (d) ) [b] )"])
def test_fast_runtime_matches_py_trees_on_lone_leaves_and_small_shapes(text: str) -> None:
    tree = parse(text)
    for seed in range(100):
        found = first_difference(run_random(tree, "py_trees", seed, 15),
                                 run_random(tree, "fast", seed, 15))
        assert found is None, f"seed {seed}: fast vs py_trees, {found}"
