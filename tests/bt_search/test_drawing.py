"""Text pictures of trees: dot source, the py_trees drawing, the indented outline."""

from __future__ import annotations

import re

import numpy as np
import pytest

from bt_search.runtime.pytrees import py_trees_drawing
from bt_search.tree.drawing import text_drawing, to_dot
from bt_search.tree.model import Kind, Tree, parse
from tests.conftest import MANUAL_TREE_TEXT, MARINE_GROUPS

EXAMPLE = parse("? ( -> ( (mine_found) ? ( ! ( (is_armed) ) [disarm] ) ) -> ( [coverage] ) )")
NODE_RE = re.compile(r"^  (n[_0-9]*) \[label=\"([^\"]*)\", shape=(\w+)(.*)\];$")
EDGE_RE = re.compile(r"^  (n[_0-9]*) -> (n[_0-9]*);$")


def trees() -> list[Tree]:
    from bt_search.grammar.core import make_grammar
    from bt_search.grammar.rollout import random_tree

    rng = np.random.default_rng(3)
    grammar = make_grammar("structured", MARINE_GROUPS, "coverage")
    return [EXAMPLE, parse(MANUAL_TREE_TEXT), parse("[a]"), parse("! ( (c) )"),
            *(random_tree(grammar, rng) for _ in range(20))]


def dot_nodes(dot: str) -> dict[str, tuple[str, str, str]]:
    out = {}
    for line in dot.splitlines():
        m = NODE_RE.match(line)
        if m:
            out[m.group(1)] = (m.group(2), m.group(3), m.group(4))
    return out


def test_text_drawing_example() -> None:
    assert text_drawing(EXAMPLE) == (
        "?\n"
        "  ->\n"
        "    (mine_found)\n"
        "    ?\n"
        "      !\n"
        "        (is_armed)\n"
        "      [disarm]\n"
        "  ->\n"
        "    [coverage]"
    )


@pytest.mark.parametrize("tree", trees(), ids=str)
def test_text_drawing_one_line_per_node(tree: Tree) -> None:
    lines = text_drawing(tree).splitlines()
    assert len(lines) == tree.size()
    for line, (path, node) in zip(lines, tree.nodes(), strict=True):
        indent = len(line) - len(line.lstrip(" "))
        assert indent == 2 * len(path)
        body = line.strip()
        if node.kind is Kind.ACTION:
            assert body == f"[{node.name}]"
        elif node.kind is Kind.CONDITION:
            assert body == f"({node.name})"
        else:
            assert body == node.kind.value


@pytest.mark.parametrize("tree", trees(), ids=str)
def test_dot_one_node_and_edge_per_tree_node(tree: Tree) -> None:
    dot = to_dot(tree)
    assert dot.startswith("digraph behavior_tree {\n") and dot.rstrip().endswith("}")
    nodes = dot_nodes(dot)
    assert len(nodes) == tree.size()
    shapes = {Kind.FALLBACK: ("?", "box"), Kind.SEQUENCE: ("→", "box"),
              Kind.NOT: ("!", "diamond")}
    for path, node in tree.nodes():
        label, shape, _ = nodes["n" + "".join(f"_{i}" for i in path)]
        if node.kind.is_leaf:
            assert (label, shape) == (node.name, "box" if node.kind is Kind.ACTION
                                      else "ellipse")
        else:
            assert (label, shape) == shapes[node.kind]
    edges = [EDGE_RE.match(line) for line in dot.splitlines() if "->" in line and "[" not in line]
    assert all(edges) and len(edges) == tree.size() - 1
    # child order is kept (ordering=out) and every edge goes from a parent to its child
    for m in edges:
        assert m is not None and m.group(2).rsplit("_", 1)[0] == m.group(1)
    assert "ordering=out" in dot


def test_dot_counts() -> None:
    counts = {(): 5, (0,): 5, (0, 0): 5, (0, 1): 2, (0, 1, 0): 2, (0, 1, 0, 0): 2}
    nodes = dot_nodes(to_dot(EXAMPLE, counts))
    assert nodes["n"][0] == "?\\n5"
    assert nodes["n_0_0"][0] == "mine_found\\n5"
    assert nodes["n_0_1_0"][0] == "!\\n2"
    assert nodes["n_0_1_1"][0] == "disarm\\n0" and "dashed" in nodes["n_0_1_1"][2]
    assert "dashed" in nodes["n_1"][2] and "dashed" not in nodes["n_0"][2]
    assert "dashed" not in to_dot(EXAMPLE)


@pytest.mark.parametrize("tree", trees(), ids=str)
def test_py_trees_drawing_one_line_per_node(tree: Tree) -> None:
    lines = py_trees_drawing(tree).splitlines()
    assert len(lines) == tree.size()
    for line, (path, node) in zip(lines, tree.nodes(), strict=True):
        assert line.startswith("    " * len(path)) and line[4 * len(path)] != " "
        label = node.name if node.kind.is_leaf else node.kind.value
        assert line.endswith(f" {label}")


def test_py_trees_drawing_example() -> None:
    text = py_trees_drawing(EXAMPLE)
    assert text.splitlines()[0].endswith(" ?")
    assert "mine_found" in text and "disarm" in text
