"""BehaviorTree.CPP v4 export/import and the ``btcpp`` runtime.

The differential test runs random trees with random leaf scripts in the real engine
(behaviortreepy, BehaviorTree.CPP 4.8.x) and in our py_trees and fast runtimes, and holds
them to the same root status every tick and the same ordered leaf tick/halt events.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bt_search.errors import UserInputError
from bt_search.grammar.groups import Group
from bt_search.runtime.btcpp import BtCppRunner, BtCppUnavailableError
from bt_search.runtime.differential import Event, first_difference, logging_factory, record_run
from bt_search.runtime.leaf import LeafFactory, Status
from bt_search.runtime.runner import RUNTIMES, TreeRunner, build_runner
from bt_search.tree.btcpp_xml import BtCppXmlError, from_btcpp_xml, leaf_ids, to_btcpp_xml
from bt_search.tree.model import Kind, Path, Tree, action, condition, fallback, not_, parse
from tests.conftest import MANUAL_TREE_TEXT, MARINE_GROUPS

try:
    import behaviortreepy as bt
except ImportError:  # the round-trip and bad-XML tests still run
    bt = None
needs_engine = pytest.mark.skipif(
    bt is None, reason="needs behaviortreepy: pip install 'bt-search[test]'")

S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING


# --- scripted leaves (logged by bt_search.runtime.differential) ---------------------------
class ScriptedLeaf:
    """Pops its next status from its script on every tick."""

    def __init__(self, script: list[Status]):
        self.script = script

    def tick(self) -> Status:
        return self.script.pop(0)

    def halt(self) -> None:
        return None


def scripted_factory(tree: Tree, scripts: dict[Path, list[Status]]) -> LeafFactory:
    """A leaf factory handing out one scripted leaf per leaf node, by path (every runtime
    makes the leaves in pre-order; :func:`logging_factory` checks that it does)."""
    made = iter([p for p, n in tree.nodes() if n.kind.is_leaf])
    return lambda kind, name: ScriptedLeaf(list(scripts[next(made)]))


def run_scripted(tree: Tree, scripts: dict[Path, list[Status]], ticks: int,
                 runtime: str) -> tuple[list[Status | None], list[list[Event]], frozenset[Path]]:
    """Root statuses per tick, leaf events per tick and at the final halt, activated."""
    run = record_run(tree, scripted_factory(tree, scripts), runtime, ticks)
    return run.statuses, [list(events) for _, _, events in run.calls], run.activated


# --- random trees and scripts --------------------------------------------------------------
ACTION_NAMES = ("a", "b", "0", "1", "go")
CONDITION_NAMES = ("c", "a", "1", "2", "Sequence")


def random_tree(rng: np.random.Generator, max_depth: int = 4) -> Tree:
    """A random valid tree: fallback root, nested sequences/fallbacks, not over conditions,
    repeated leaf names, names shared by actions and conditions, digit names."""

    def node(depth: int) -> Tree:
        if depth >= max_depth or rng.random() < 0.45:
            r = rng.random()
            if r < 0.45:
                return action(str(rng.choice(ACTION_NAMES)))
            c = condition(str(rng.choice(CONDITION_NAMES)))
            return not_(c) if r > 0.8 else c
        kind = Kind.SEQUENCE if rng.random() < 0.6 else Kind.FALLBACK
        return Tree(kind, "", tuple(node(depth + 1) for _ in range(int(rng.integers(1, 5)))))

    return fallback(*(node(1) for _ in range(int(rng.integers(1, 5)))))


def random_scripts(tree: Tree, rng: np.random.Generator,
                   ticks: int) -> dict[Path, list[Status]]:
    scripts = {}
    for path, n in tree.nodes():
        if n.kind is Kind.ACTION:
            p = rng.dirichlet(np.ones(3))  # some leaves mostly run, others mostly finish
            scripts[path] = [(S, F, R)[int(i)] for i in rng.choice(3, size=ticks, p=p)]
        elif n.kind is Kind.CONDITION:
            q = float(rng.uniform(0.1, 0.9))
            scripts[path] = [S if x < q else F for x in rng.random(ticks)]
    return scripts


def grammar_trees(rng: np.random.Generator, count: int) -> Iterator[Tree]:
    from bt_search.grammar.core import VARIANTS, make_grammar
    from bt_search.grammar.rollout import random_tree as random_derivation

    mult = (Group("all", tuple(map(str, range(7))), tuple(map(str, range(4)))),)
    grammars = [make_grammar(v, MARINE_GROUPS, "coverage") for v in VARIANTS]
    grammars += [make_grammar(v, mult, None) for v in ("structured", "no_structure")]
    for k in range(count):
        yield random_derivation(grammars[k % len(grammars)], rng)


# --- the differential test -----------------------------------------------------------------
def assert_same_runs(tree: Tree, scripts: dict[Path, list[Status]], ticks: int,
                     where: str) -> tuple[list[Status | None], list[list[Event]], frozenset[Path]]:
    """Run all three runtimes; return the py_trees run after checking the others equal it
    (:func:`bt_search.runtime.differential.first_difference`, as ``check_task`` does)."""
    reference = record_run(tree, scripted_factory(tree, scripts), "py_trees", ticks)
    for runtime in ("btcpp", "fast"):
        other = record_run(tree, scripted_factory(tree, scripts), runtime, ticks)
        found = first_difference(reference, other)
        assert found is None, f"{where}: {runtime} vs py_trees, {found}, tree {tree}"
    return (reference.statuses, [list(events) for _, _, events in reference.calls],
            reference.activated)


@needs_engine
def test_differential_random_trees_btcpp_py_trees_fast() -> None:
    rng = np.random.default_rng(20240601)
    ticks = 12
    trees = [random_tree(rng) for _ in range(500)] + list(grammar_trees(rng, 150))
    running_seen = halts_seen = 0
    for k, tree in enumerate(trees):
        scripts = random_scripts(tree, rng, ticks)
        statuses, events, _ = assert_same_runs(tree, scripts, ticks, f"tree #{k}")
        halts_seen += sum(e[0] == "halt" for tick in events[:-1] for e in tick)
        running_seen += R in statuses
    # the scripts exercise pre-emption, not just trees that finish every tick
    assert halts_seen > 300 and running_seen > 300


# --- status tables (py_trees habit: expected statuses per tick) ----------------------------
@needs_engine
def test_reactive_fallback_with_two_running_children() -> None:
    # BehaviorTree.CPP can throw "only a single child can return RUNNING" here when its
    # exception is enabled; it is off by default in 4.x, and the earlier runner is halted.
    tree = parse("? ( [a] [b] )")
    a, b = (0,), (1,)
    # tick | a | b | root | events
    # 1    | F | R | R    | tick a, tick b
    # 2    | R | - | R    | tick a, halt b      (a higher-priority child runs: b pre-empted)
    # 3    | F | R | R    | tick a, tick b      (b starts afresh)
    # 4    | S | - | S    | tick a, halt b
    scripts = {a: [F, R, F, S], b: [R, R]}
    statuses, events, _ = run_scripted(tree, scripts, 4, "btcpp")
    assert statuses == [R, R, R, S]
    assert events[:4] == [
        [("tick", a), ("tick", b)],
        [("tick", a), ("halt", b)],
        [("tick", a), ("tick", b)],
        [("tick", a), ("halt", b)],
    ]
    assert_same_runs(tree, scripts, 4, "two running children")


@needs_engine
def test_reactive_sequence_restarts_and_halts() -> None:
    tree = parse("? ( -> ( (ok) [a] [b] ) )")
    ok, a, b = (0, 0), (0, 1), (0, 2)
    # tick | ok | a | b | root | events
    # 1    | S  | S | R | R    | tick ok, tick a, tick b
    # 2    | S  | R | - | R    | tick ok, tick a, halt b   (a earlier child runs again)
    # 3    | F  | - | - | F    | tick ok, halt a           (condition fails: a halted)
    scripts = {ok: [S, S, F], a: [S, R], b: [R]}
    statuses, events, activated = run_scripted(tree, scripts, 3, "btcpp")
    assert statuses == [R, R, F]
    assert events == [
        [("tick", ok), ("tick", a), ("tick", b)],
        [("tick", ok), ("tick", a), ("halt", b)],
        [("tick", ok), ("halt", a)],
        [],
    ]
    assert activated == {(), (0,), ok, a, b}
    assert_same_runs(tree, scripts, 3, "sequence")


@needs_engine
def test_final_halt_reaches_the_running_action() -> None:
    tree = parse("? ( -> ( ! ( (busy) ) [work] ) )")
    statuses, events, activated = run_scripted(
        tree, {(0, 0, 0): [F], (0, 1): [R]}, 1, "btcpp")
    assert statuses == [R]
    assert events == [[("tick", (0, 0, 0)), ("tick", (0, 1))], [("halt", (0, 1))]]
    assert activated == {(), (0,), (0, 0), (0, 0, 0), (0, 1)}


@needs_engine
def test_plain_sequence_would_not_be_reactive() -> None:
    """Why ReactiveSequence: a plain <Sequence> skips the condition while an action runs."""
    log: list[str] = []
    factory = bt.BehaviorTreeFactory()

    def logged(name: str, status: object) -> Callable[[object], object]:
        def callback(node: object) -> object:
            log.append(name)
            return status

        return callback

    factory.register_simple_condition("ok", logged("ok", bt.NodeStatus.SUCCESS))
    work = logged("work", bt.NodeStatus.RUNNING)
    factory.register_simple_stateful_action("work", work, work, None)
    xml = to_btcpp_xml(parse("-> ( (ok) [work] )"))
    for element, expected in (("ReactiveSequence", ["ok", "work"] * 2), ("Sequence",
                                                                         ["ok", "work", "work"])):
        engine = factory.create_tree_from_text(xml.replace("ReactiveSequence", element))
        log.clear()
        engine.tick_exactly_once()
        engine.tick_exactly_once()
        assert log == expected, element
        engine.halt_tree()


@needs_engine
def test_generic_leaf_form_is_rejected_under_reactive_sequence() -> None:
    """Why leaf IDs like ``action.0``: BehaviorTree.CPP 4.8.2 refuses ``<Action ID="0"/>`` as
    a direct child of a ReactiveSequence ("Unknown node type: Action"). If this starts to
    pass after an upgrade, the generic form became usable."""
    factory = bt.BehaviorTreeFactory()
    factory.register_simple_condition("0", lambda node: bt.NodeStatus.SUCCESS)
    xml = ('<root BTCPP_format="4"><BehaviorTree ID="MainTree"><ReactiveSequence>'
           '<Condition ID="0"/></ReactiveSequence></BehaviorTree></root>')
    with pytest.raises(RuntimeError, match="Unknown node type: Condition"):
        factory.create_tree_from_text(xml)
    factory.create_tree_from_text(xml.replace("ReactiveSequence", "ReactiveFallback"))


@needs_engine
def test_exported_xml_itself_loads_in_the_engine() -> None:
    """The exported XML (TreeNodesModel and all, no instance names) loads and ticks."""
    trees = [parse(MANUAL_TREE_TEXT), parse("? ( -> ( (0) (1) [0] ) -> ( ! ( (2) ) [6] ) )"),
             parse("? ( -> ( (Action) [Sequence] [action.x] ) [x] (x) )")]
    for tree in trees:
        factory = bt.BehaviorTreeFactory()
        for (kind, _), node_id in leaf_ids(tree).items():
            if kind is Kind.CONDITION:
                factory.register_simple_condition(node_id, lambda node: bt.NodeStatus.FAILURE)
            else:
                factory.register_simple_stateful_action(
                    node_id, lambda node: bt.NodeStatus.RUNNING,
                    lambda node: bt.NodeStatus.RUNNING, None)
        engine = factory.create_tree_from_text(to_btcpp_xml(tree))
        assert engine.tick_exactly_once() == bt.NodeStatus.RUNNING
        engine.halt_tree()


# --- the runner ----------------------------------------------------------------------------
class Boom:
    def tick(self) -> Status:
        raise ValueError("leaf exploded")

    def halt(self) -> None:
        return None


@needs_engine
def test_leaf_exceptions_are_reraised() -> None:
    runner = BtCppRunner(parse("? ( (c) [a] )"), lambda kind, name: Boom())
    with pytest.raises(ValueError, match="leaf exploded"):
        runner.tick()


@needs_engine
def test_dropping_a_runner_sends_no_halts() -> None:
    log: list[Event] = []
    tree = parse("? ( [a] )")
    runner = build_runner(tree, logging_factory(tree, scripted_factory(tree, {(0,): [R]}), log),
                          "btcpp")
    runner.tick()
    del runner  # BehaviorTree.CPP's ~Tree halts the tree; the other runtimes do not
    assert log == [("tick", (0,))]


@needs_engine
def test_build_runner_knows_btcpp() -> None:
    assert "btcpp" in RUNTIMES
    runner: TreeRunner = build_runner(parse("? ( [a] )"), lambda k, n: Boom(), "btcpp")
    assert isinstance(runner, BtCppRunner)


def test_missing_binding_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "behaviortreepy", None)
    with pytest.raises(BtCppUnavailableError, match=r"pip install 'bt-search\[test\]'"):
        BtCppRunner(parse("? ( [a] )"), lambda k, n: Boom())


# --- export --------------------------------------------------------------------------------
def test_export_shape() -> None:
    xml = to_btcpp_xml(parse("? ( -> ( (mine_found) ? ( ! ( (is_armed) ) [disarm] ) ) )"))
    assert xml.startswith('<?xml version="1.0" encoding="UTF-8"?>\n'
                          '<root BTCPP_format="4" main_tree_to_execute="MainTree">\n'
                          '  <BehaviorTree ID="MainTree">\n'
                          "    <ReactiveFallback>\n"
                          "      <ReactiveSequence>\n"
                          "        <mine_found/>\n")
    assert "<Inverter>\n            <is_armed/>\n          </Inverter>" in xml
    assert ('  <TreeNodesModel>\n    <Action ID="disarm"/>\n    <Condition ID="is_armed"/>\n'
            '    <Condition ID="mine_found"/>\n  </TreeNodesModel>') in xml
    assert "<Fallback" not in xml and "<Sequence" not in xml


@pytest.mark.parametrize(("text", "expected"), [
    ("? ( [go] (ok) )", {(Kind.ACTION, "go"): "go", (Kind.CONDITION, "ok"): "ok"}),
    ("? ( (0) [0] [6] )", {(Kind.ACTION, "0"): "action.0", (Kind.ACTION, "6"): "action.6",
                           (Kind.CONDITION, "0"): "condition.0"}),
    ("? ( (x) [x] )", {(Kind.ACTION, "x"): "action.x", (Kind.CONDITION, "x"): "condition.x"}),
    ("? ( [Delay] [Action] [action.y] [condition.z] [a-b.c] [_u] )",
     {(Kind.ACTION, "Delay"): "action.Delay", (Kind.ACTION, "Action"): "action.Action",
      (Kind.ACTION, "action.y"): "action.action.y",
      (Kind.ACTION, "condition.z"): "action.condition.z",
      (Kind.ACTION, "a-b.c"): "a-b.c", (Kind.ACTION, "_u"): "_u"}),
])
def test_leaf_ids(text: str, expected: dict[tuple[Kind, str], str]) -> None:
    assert leaf_ids(parse(text)) == expected


# --- round trips ---------------------------------------------------------------------------
NAMES = st.sampled_from(["a", "b", "go_to", "0", "1", "x-y", "z.w", "_u", "Sequence",
                         "Inverter", "Action", "root", "action.q", "condition.r", "xml"])
LEAVES = st.one_of(NAMES.map(action), NAMES.map(condition), NAMES.map(condition).map(not_))
TREES = st.recursive(
    LEAVES,
    lambda kids: st.builds(lambda k, cs: Tree(k, "", tuple(cs)),
                           st.sampled_from([Kind.FALLBACK, Kind.SEQUENCE]),
                           st.lists(kids, min_size=1, max_size=4)),
    max_leaves=25,
)


@settings(max_examples=300, deadline=None)
@given(TREES)
def test_round_trip(tree: Tree) -> None:
    assert from_btcpp_xml(to_btcpp_xml(tree)) == tree


def test_round_trip_grammar_trees() -> None:
    for tree in grammar_trees(np.random.default_rng(7), 100):
        assert from_btcpp_xml(to_btcpp_xml(tree)) == tree


# --- import of hand-written XML ------------------------------------------------------------
def test_import_hand_written() -> None:
    xml = """<?xml version="1.0"?>
<!-- written by hand -->
<root BTCPP_format="4">
  <BehaviorTree ID="Main" _description="demo">
    <Fallback name="top">
      <Sequence>
        <Condition ID="mine_found" name="any label"/>
        <Control ID="ReactiveFallback">
          <Decorator ID="Inverter"><is_armed/></Decorator>
          <Action ID="disarm" _uid="7"/>
        </Control>
      </Sequence>
      <ReactiveSequence><action.0/><condition.0/></ReactiveSequence>
      <coverage/>
    </Fallback>
  </BehaviorTree>
  <TreeNodesModel>
    <Condition ID="is_armed"><input_port name="unused"/></Condition>
    <Action ID="coverage"/>
  </TreeNodesModel>
</root>"""
    assert from_btcpp_xml(xml) == parse(
        "? ( -> ( (mine_found) ? ( ! ( (is_armed) ) [disarm] ) ) -> ( [0] (0) ) [coverage] )")


# --- rejected input ------------------------------------------------------------------------
def doc(body: str, model: str = "") -> str:
    return ('<root BTCPP_format="4" main_tree_to_execute="MainTree">\n'
            '  <BehaviorTree ID="MainTree">\n'
            f"{body}\n"
            "  </BehaviorTree>\n"
            f"  <TreeNodesModel>{model}</TreeNodesModel>\n"
            "</root>\n")


MODEL = '<Action ID="a"/><Condition ID="c"/>'
BAD = [
    # (xml, element named in the message, line)
    (doc("<ReactiveFallback>\n<Parallel>\n<a/>\n</Parallel>\n</ReactiveFallback>", MODEL),
     "Parallel", 4),
    (doc('<RetryUntilSuccessful num_attempts="3">\n<a/>\n</RetryUntilSuccessful>', MODEL),
     "RetryUntilSuccessful", 3),
    (doc('<ReactiveFallback>\n<SubTree ID="other"/>\n</ReactiveFallback>', MODEL), "SubTree", 4),
    (doc("<ReactiveFallback>\n<Inverter>\n<a/>\n</Inverter>\n</ReactiveFallback>", MODEL),
     "Inverter", 4),
    (doc("<ReactiveFallback>\n<Inverter>\n<c/>\n<c/>\n</Inverter>\n</ReactiveFallback>", MODEL),
     "Inverter", 4),
    (doc("<ReactiveFallback>\n<ReactiveSequence/>\n</ReactiveFallback>", MODEL),
     "ReactiveSequence", 4),
    (doc('<ReactiveFallback>\n<a speed="{v}"/>\n</ReactiveFallback>', MODEL), "a", 4),
    (doc('<ReactiveFallback>\n<a _skipIf="x"/>\n</ReactiveFallback>', MODEL), "a", 4),
    (doc("<ReactiveFallback>\n<mystery/>\n</ReactiveFallback>", MODEL), "mystery", 4),
    (doc("<ReactiveFallback>\n<a>\n<c/>\n</a>\n</ReactiveFallback>", MODEL), "a", 4),
    (doc('<ReactiveFallback>\n<Action ID="c"/>\n</ReactiveFallback>', MODEL), "Action", 4),
    (doc('<ReactiveFallback>\n<Action ID="move to"/>\n</ReactiveFallback>', MODEL), "Action", 4),
    (doc('<ReactiveFallback>\n<Action ID="Sequence"/>\n</ReactiveFallback>', MODEL), "Action", 4),
    (doc('<ReactiveFallback>\n<Action/>\n</ReactiveFallback>', MODEL), "Action", 4),
    (doc('<ReactiveFallback>\n<Control ID="MyParallel"><a/></Control>\n</ReactiveFallback>',
         MODEL), "Control", 4),
    (doc('<ReactiveFallback>\n<a ID="a"/>\n</ReactiveFallback>', MODEL), "a", 4),
    (doc("<ReactiveFallback>\n<condition.x/>\n</ReactiveFallback>", '<Action ID="condition.x"/>'),
     "condition.x", 4),
    (doc("<ReactiveFallback>\n<d/>\n</ReactiveFallback>", '<Decorator ID="d"/>'), "d", 4),
    (doc("<ReactiveFallback>\nhello\n<a/>\n</ReactiveFallback>", MODEL), "ReactiveFallback", 4),
    (doc("<a/>\n<c/>", MODEL), "BehaviorTree", 2),
    (doc("<ReactiveFallback>\n<a/>\n</ReactiveSequence>", MODEL), "ReactiveFallback", 5),
    (doc("<ReactiveFallback>\n<a/>", MODEL), "ReactiveFallback", 5),
    (doc("<ReactiveFallback>\n<a x=\"&bogus;\"/>\n</ReactiveFallback>", MODEL),
     "ReactiveFallback", 4),
    ('<root BTCPP_format="3">\n<BehaviorTree ID="MainTree"><a/></BehaviorTree>\n</root>',
     "root", 1),
    ('<BehaviorTree ID="MainTree">\n<a/>\n</BehaviorTree>', "BehaviorTree", 1),
    ('<root main_tree_to_execute="Other">\n<BehaviorTree ID="MainTree">\n<Action ID="a"/>\n'
     "</BehaviorTree>\n</root>", "root", 1),
    ('<root>\n<BehaviorTree ID="A"><Action ID="a"/></BehaviorTree>\n'
     '<BehaviorTree ID="B"><Action ID="a"/></BehaviorTree>\n</root>', "BehaviorTree", 3),
    ('<root>\n<include path="other.xml"/>\n</root>', "include", 2),
    ('<root>\n<TreeNodesModel><Action ID="a"/></TreeNodesModel>\n'
     '<TreeNodesModel><Condition ID="a"/></TreeNodesModel>\n</root>', "TreeNodesModel", 3),
    ('<root>\n<BehaviorTree><a/></BehaviorTree>\n<TreeNodesModel>\n<Action ID="a"/>\n'
     '<Condition ID="a"/>\n</TreeNodesModel>\n</root>', "Condition", 5),
    # entities: refused at the DOCTYPE, never expanded or fetched
    ('<?xml version="1.0"?>\n<!DOCTYPE root [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;">]>\n'
     "<root><BehaviorTree><Action ID=\"&lol2;\"/></BehaviorTree></root>", "!DOCTYPE", 2),
    ('<?xml version="1.0"?>\n<!DOCTYPE root SYSTEM "file:///etc/passwd">\n<root/>',
     "!DOCTYPE", 2),
]


@pytest.mark.parametrize(("xml", "element", "line"), BAD)
def test_bad_xml_names_element_and_line(xml: str, element: str, line: int) -> None:
    with pytest.raises(BtCppXmlError) as info:
        from_btcpp_xml(xml, source="bad.xml")
    message = str(info.value)
    assert isinstance(info.value, UserInputError)
    assert message.startswith(f"bad.xml: line {line}: "), message
    assert f"<{element}>" in message, message
    assert info.value.line == line


def test_empty_document() -> None:
    with pytest.raises(BtCppXmlError, match="line 1: malformed XML"):
        from_btcpp_xml("")


def test_bad_messages_say_what_is_wrong() -> None:
    def message(xml: str) -> str:
        with pytest.raises(BtCppXmlError) as info:
            from_btcpp_xml(xml)
        return str(info.value)

    assert "Parallel is not supported" in message(doc("<Parallel><a/></Parallel>", MODEL))
    assert "port" in message(doc('<a speed="{v}"/>', MODEL))
    assert "subtrees are not supported" in message(doc('<SubTree ID="x"/>', MODEL))
    assert "cannot be represented" in message(doc("<Inverter><a/></Inverter>", MODEL))
    assert "needs at least one child" in message(doc("<Sequence/>", MODEL))
    assert "declare it in the <TreeNodesModel>" in message(doc("<zz/>", MODEL))
    assert "DOCTYPE is not allowed" in message('<!DOCTYPE root [<!ENTITY e "x">]><root/>')
