"""Pictures of trees as text: Graphviz dot source, the py_trees drawing, an indented outline.

Nothing here needs the Graphviz binary: :func:`to_dot` returns dot source to render
elsewhere (``dot -Tpng``). The dot drawing follows the paper's figures: a fallback is a box
with ``?``, a sequence a box with ``→``, a not-decorator a diamond with ``!``, an action a
box with its name and a condition an ellipse. With ``counts`` (ticks per node path, e.g. an
episode's activations) every node shows its count, and nodes never ticked are drawn dashed
and grey.
"""

from __future__ import annotations

from collections.abc import Mapping

from bt_search.tree.model import Kind, Path, Tree

__all__ = ["text_drawing", "to_dot"]

_DOT_SHAPE = {
    Kind.FALLBACK: ("?", "box"),
    Kind.SEQUENCE: ("→", "box"),
    Kind.NOT: ("!", "diamond"),
    Kind.ACTION: (None, "box"),
    Kind.CONDITION: (None, "ellipse"),
}


def _dot_id(path: Path) -> str:
    return "n" + "".join(f"_{i}" for i in path)


def _dot_string(text: str) -> str:
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


def to_dot(tree: Tree, counts: Mapping[Path, int] | None = None) -> str:
    """Graphviz dot source for ``tree`` (node ids ``n``, ``n_0``, ``n_0_1``: the paths).

    ``counts`` maps node paths to tick counts; when given, labels show them and nodes with
    no ticks are drawn dashed and grey (the paper's "inactive" nodes).
    """
    lines = [
        "digraph behavior_tree {",
        "  graph [ordering=out, nodesep=0.3, ranksep=0.45];",
        '  node [fontname="Helvetica", fontsize=12, margin="0.1,0.05"];',
        "  edge [arrowhead=none];",
    ]
    edges = []
    for path, node in tree.nodes():
        glyph, shape = _DOT_SHAPE[node.kind]
        label = glyph if glyph is not None else node.name
        attrs = [f"shape={shape}"]
        styles = ["bold"] if node.kind.is_composite else []
        if node.kind is Kind.NOT:
            attrs.append('margin="0.02,0.02"')
        if counts is not None:
            count = counts.get(path, 0)
            label += f"\n{count}"
            if count == 0:
                styles.append("dashed")
                attrs += ["color=gray50", "fontcolor=gray50"]
        if styles:
            attrs.append(f'style="{",".join(styles)}"')
        attrs.insert(0, f"label={_dot_string(label)}")
        lines.append(f"  {_dot_id(path)} [{', '.join(attrs)}];")
        if path:
            edges.append(f"  {_dot_id(path[:-1])} -> {_dot_id(path)};")
    return "\n".join([*lines, *edges, "}", ""])


def text_drawing(tree: Tree) -> str:
    """An indented outline, one node per line, two spaces per level::

        ?
          ->
            (mine_found)
            [disarm]
    """
    lines = []
    for path, node in tree.nodes():
        if node.kind is Kind.ACTION:
            label = f"[{node.name}]"
        elif node.kind is Kind.CONDITION:
            label = f"({node.name})"
        else:
            label = node.kind.value
        lines.append("  " * len(path) + label)
    return "\n".join(lines)
