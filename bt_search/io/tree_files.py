"""Reading a tree from what a user hands in: tree text, a text file, a run's ``best.json``
or BehaviorTree.CPP v4 XML."""

from __future__ import annotations

import json
import os

from bt_search.errors import UserInputError
from bt_search.tree.model import Tree, parse

MAX_TREE_FILE_BYTES = 2_000_000
TREE_FILE_SUFFIXES = (".txt", ".xml", ".json", ".tree", ".bt")


def looks_like_file(arg: str) -> bool:
    """Is ``arg`` meant as a file name rather than tree text? True when it exists, or when
    it does not start like a tree and has a tree file's suffix or a path separator."""
    return os.path.exists(arg) or (
        not arg.lstrip().startswith(("?", "->", "!", "<!>", "[", "(", "<"))
        and (arg.endswith(TREE_FILE_SUFFIXES) or os.sep in arg))


def load_tree(arg: str) -> tuple[Tree, str]:
    """The tree ``arg`` names and where it came from (the file name, or ``"tree"`` for
    literal text). A file is read as XML (``.xml`` or an XML start), a ``best.json``
    (``.json`` or a ``{`` start: an object with a ``tree`` string) or tree text. Raises
    :class:`~bt_search.errors.UserInputError` naming the file on any problem."""
    if not looks_like_file(arg):
        return parse(arg, "tree"), "tree"
    if not os.path.isfile(arg):
        raise UserInputError(f"{arg}: no such file")
    try:
        with open(arg, encoding="utf-8") as f:
            text = f.read(MAX_TREE_FILE_BYTES + 1)
    except (OSError, UnicodeDecodeError) as e:
        raise UserInputError(f"{arg}: cannot read: {e}") from None
    if len(text) > MAX_TREE_FILE_BYTES:
        raise UserInputError(f"{arg}: file too large for a tree (over 2 MB)")
    stripped = text.lstrip()
    if arg.endswith(".xml") or stripped.startswith("<?xml") or stripped.startswith("<root"):
        from bt_search.tree.btcpp_xml import from_btcpp_xml

        return from_btcpp_xml(text, arg), arg
    if arg.endswith(".json") or stripped.startswith("{"):
        try:
            data = json.loads(text)
        except ValueError as e:
            raise UserInputError(f"{arg}: not valid JSON: {e}") from None
        if not isinstance(data, dict) or not isinstance(data.get("tree"), str):
            raise UserInputError(f"{arg}: expected a JSON object with a 'tree' string "
                                 "(a run's best.json)")
        return parse(data["tree"], f"{arg}: tree"), arg
    return parse(text.strip(), arg), arg


def learned_on(tree_arg: str) -> str | None:
    """The scenario a run's ``best.json`` says its tree was learned on (``scenario``);
    None for tree text or any other file."""
    if not tree_arg.endswith(".json"):
        return None
    try:
        with open(tree_arg, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError):
        return None  # load_tree names the file's problem
    name = data.get("scenario") if isinstance(data, dict) else None
    return name if isinstance(name, str) else None


TREE_FORMATS = ("text", "canonical", "py_trees", "dot", "btcpp", "png")
"""What :func:`format_tree` writes: an indented drawing, the canonical one-line text, the
py_trees drawing, Graphviz dot, BehaviorTree.CPP v4 XML, or a PNG picture."""


def format_tree(tree: Tree, fmt: str) -> bytes:
    """``tree`` in the format ``fmt`` (one of :data:`TREE_FORMATS`); text ends with a
    newline and is UTF-8."""
    if fmt == "png":
        from bt_search.tree.picture import tree_png

        return tree_png(tree)
    if fmt == "canonical":
        text = str(tree) + "\n"
    elif fmt == "text":
        from bt_search.tree.drawing import text_drawing

        text = text_drawing(tree)
    elif fmt == "py_trees":
        from bt_search.runtime.pytrees import py_trees_drawing

        text = py_trees_drawing(tree)
    elif fmt == "dot":
        from bt_search.tree.drawing import to_dot

        text = to_dot(tree)
    elif fmt == "btcpp":
        from bt_search.tree.btcpp_xml import to_btcpp_xml

        text = to_btcpp_xml(tree)
    else:
        raise UserInputError(f"unknown tree format {fmt!r}; allowed: {', '.join(TREE_FORMATS)}")
    return (text if text.endswith("\n") else text + "\n").encode("utf-8")
