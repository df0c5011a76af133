"""Deep nesting: one limit (MAX_DEPTH) everywhere. Trees at the limit work in every runtime,
drawing and export, even when called from deep in a stack; deeper text or XML is refused
with a one-line error (exit 2 on the command line), never a RecursionError."""

from __future__ import annotations

import pathlib
from collections.abc import Callable
from typing import TypeVar

import pytest

from bt_search.cli import main
from bt_search.errors import TreeSyntaxError
from bt_search.runtime.leaf import Status
from bt_search.runtime.pytrees import py_trees_drawing
from bt_search.runtime.runner import RUNTIMES, build_runner
from bt_search.tree.btcpp_xml import BtCppXmlError, from_btcpp_xml, to_btcpp_xml
from bt_search.tree.drawing import text_drawing, to_dot
from bt_search.tree.model import MAX_DEPTH, Kind, Tree, action, condition, fallback, parse
from bt_search.tree.picture import tree_figure

T = TypeVar("T")
S, F, R = Status.SUCCESS, Status.FAILURE, Status.RUNNING
STACK_IN_USE = 250
"""Frames already on the stack when the deep work starts (a CLI, a learner, a test runner)."""


def deep_text(levels: int) -> str:
    """A chain of ``levels`` levels: sequences with a condition guard, ending in
    ``? ( ! ( (c) ) [a] )`` (so every node kind is on the way down)."""
    seqs = levels - 3
    return "-> ( (g) " * seqs + "? ( ! ( (c) ) [a] )" + " )" * seqs


def deep_xml(levels: int) -> str:
    body = "<ReactiveSequence>" * levels + "<a/>" + "</ReactiveSequence>" * levels
    return ('<root BTCPP_format="4"><BehaviorTree ID="MainTree">' + body +
            '</BehaviorTree><TreeNodesModel><Action ID="a"/></TreeNodesModel></root>')


def from_deep_stack(fn: Callable[[], T], frames: int = STACK_IN_USE) -> T:
    if frames == 0:
        return fn()
    return from_deep_stack(fn, frames - 1)


@pytest.fixture(scope="module")
def at_limit() -> Tree:
    tree = parse(deep_text(MAX_DEPTH))
    assert tree.depth() == MAX_DEPTH
    return tree


# --- refused beyond the limit ---------------------------------------------------------------
@pytest.mark.parametrize("text", [
    "? ( " * 5000 + "[a]" + " )" * 5000,
    "-> ( ! ( " * 2500 + "(c)" + " ) )" * 2500,
    "? ( " * 5000,  # deep and unbalanced
    deep_text(MAX_DEPTH + 1),
])
def test_show_refuses_deep_text_in_one_line(text: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["show", text]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"nesting deeper than {MAX_DEPTH} levels" in err


def test_show_refuses_deep_text_and_xml_files(tmp_path: pathlib.Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    for name, text in (("deep.txt", "? ( " * 5000 + "[a]" + " )" * 5000),
                       ("deep.xml", deep_xml(5000)), ("just-over.xml", deep_xml(MAX_DEPTH))):
        path = tmp_path / name
        path.write_text(text)
        assert main(["show", str(path), "--format", "canonical"]) == 2, name
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err, err
        assert err.startswith(f"error: {path}: ") and "nesting deeper than" in err


def test_the_limit_is_exact() -> None:
    parse(deep_text(MAX_DEPTH))
    with pytest.raises(TreeSyntaxError) as e:
        parse(deep_text(MAX_DEPTH + 1))
    # refused at the '!', the first operator whose children would be too deep
    assert e.value.position == len("-> ( (g) ") * (MAX_DEPTH - 2) + len("? ( ")
    assert from_btcpp_xml(deep_xml(MAX_DEPTH - 1)).depth() == MAX_DEPTH
    with pytest.raises(BtCppXmlError, match="line 1: <a>: nesting deeper"):
        from_btcpp_xml(deep_xml(MAX_DEPTH))


def test_constructors_refuse_deeper_trees() -> None:
    tree = action("a")
    for _ in range(MAX_DEPTH - 1):
        tree = fallback(tree)
    assert tree.depth() == MAX_DEPTH
    with pytest.raises(ValueError, match=f"at most {MAX_DEPTH} levels"):
        fallback(condition("c"), tree)


# --- everything works at the limit ----------------------------------------------------------
def test_text_structure_and_pruning_at_the_limit(at_limit: Tree) -> None:
    def work() -> None:
        assert parse(str(at_limit)) == at_limit
        nodes = list(at_limit.nodes())
        assert len(nodes) == at_limit.size() == 2 * (MAX_DEPTH - 3) + 4
        assert max(len(p) for p, _ in nodes) == MAX_DEPTH - 1
        assert at_limit.prune(p for p, _ in nodes) == at_limit
        unreached = next(p for p, n in nodes if n.kind is Kind.ACTION)
        pruned = at_limit.prune(p for p, _ in nodes if p != unreached)
        assert str(pruned) == str(at_limit).replace(" [a]", "")

    from_deep_stack(work)


def test_drawings_and_exports_at_the_limit(at_limit: Tree) -> None:
    def work() -> None:
        assert len(text_drawing(at_limit).splitlines()) == at_limit.size()
        assert to_dot(at_limit).count(" -> ") == at_limit.size() - 1
        assert len(py_trees_drawing(at_limit).splitlines()) >= at_limit.size()
        assert from_btcpp_xml(to_btcpp_xml(at_limit)) == at_limit
        assert len(tree_figure(at_limit, legend=False).axes[0].patches) == at_limit.size()

    from_deep_stack(work)


def test_show_at_the_limit(at_limit: Tree, tmp_path: pathlib.Path,
                           capsys: pytest.CaptureFixture[str]) -> None:
    text = str(at_limit)
    for fmt in ("text", "canonical", "py_trees", "dot", "btcpp"):
        assert main(["show", text, "--format", fmt]) == 0, fmt
    out = capsys.readouterr().out
    assert text in out
    xml = tmp_path / "limit.xml"
    xml.write_text(to_btcpp_xml(at_limit))
    assert main(["show", str(xml), "--format", "canonical"]) == 0
    assert capsys.readouterr().out == text + "\n"


class Scripted:
    """Guards succeed twice then fail; ``c`` fails once then succeeds; ``a`` runs."""

    def __init__(self, kind: Kind, name: str, log: list[str]):
        self.kind, self.name, self.log, self.ticks = kind, name, log, 0

    def tick(self) -> Status:
        self.ticks += 1
        self.log.append(f"tick {self.name}")
        if self.kind is Kind.ACTION:
            return R
        if self.name == "c":
            return F if self.ticks == 1 else S
        return S if self.ticks <= 2 else F

    def halt(self) -> None:
        self.log.append(f"halt {self.name}")


@pytest.mark.parametrize("runtime", RUNTIMES)
def test_every_runtime_runs_a_tree_at_the_limit(runtime: str, at_limit: Tree) -> None:
    # tick | guards (g) | c | ! ( (c) ) | a | root | events
    # 1    | S          | F | S         | - | S    | every guard, c
    # 2    | S          | S | F         | R | R    | every guard, c, a
    # 3    | F (first)  | - | -         | - | F    | the first guard, then halt a (pre-empted)
    def work() -> tuple[list[Status], list[list[str]], int]:
        log: list[str] = []
        runner = build_runner(at_limit, lambda kind, name: Scripted(kind, name, log), runtime)
        statuses, logs = [], []
        for _ in range(3):
            log.clear()
            statuses.append(runner.tick())
            logs.append(list(log))
        runner.halt()
        return statuses, logs, len(runner.activated())

    statuses, logs, activated = from_deep_stack(work)
    guards = ["tick g"] * (MAX_DEPTH - 3)
    assert statuses == [S, R, F]
    assert logs[0] == [*guards, "tick c"]
    assert logs[1] == [*guards, "tick c", "tick a"]
    assert logs[2] == ["tick g", "halt a"]
    assert activated == at_limit.size()
