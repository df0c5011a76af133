"""BehaviorTree.CPP v4 XML: export and import.

:func:`to_btcpp_xml` writes a tree as BehaviorTree.CPP v4 XML (the format robots deploy and
Groot2 edits), :func:`from_btcpp_xml` reads such XML back (refusing nesting deeper than
:data:`~bt_search.tree.model.MAX_DEPTH` levels); the ``btcpp`` runtime
(:mod:`bt_search.runtime.btcpp`) runs the exported XML in the real engine.

Element choices (checked against BehaviorTree.CPP 4.8.2 by the differential test in
``tests/bt_search/test_btcpp.py``):

* fallback -> ``<ReactiveFallback>``, sequence -> ``<ReactiveSequence>``: every tick starts
  again at the first child, and when a child returns RUNNING every other child is halted,
  which is section 3 of DESIGN.md. Plain ``<Fallback>``/``<Sequence>`` resume at the running
  child instead. Several children may return RUNNING on different ticks: the optional
  "only a single child can return RUNNING" exception is off by default in 4.x.
* not -> ``<Inverter>`` over the condition.
* a leaf -> an element named by its registration ID, ``<disarm/>``, declared in the
  ``<TreeNodesModel>`` as ``<Action ID="disarm"/>`` or ``<Condition ID="mine_found"/>``.

Leaf IDs. A leaf's ID is its name, except where that cannot work; then the ID is the name
behind a kind prefix, ``action.NAME`` or ``condition.NAME``:

* names that are not XML element names (the multiplication task's ``0``, ``1``, ...). The
  generic form ``<Action ID="0"/>`` is not an option: BehaviorTree.CPP 4.8.2 rejects it as a
  direct child of a ``ReactiveSequence`` ("Unknown node type: Action");
* names used for an action and a condition in the same tree (one ID has one node type);
* names of BehaviorTree.CPP built-in nodes (``Sequence``, ``Delay``, ...) and of the generic
  elements (``Action``, ``Condition``, ...);
* names that start with a prefix themselves, so that the mapping stays one-to-one.

:func:`from_btcpp_xml` strips the prefix again, so ``from_btcpp_xml(to_btcpp_xml(t)) == t``.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from xml.sax.saxutils import quoteattr

from bt_search.tree.model import MAX_DEPTH, NAME_PATTERN, Kind, Path, Tree
from bt_search.tree.xml_elements import BtCppXmlError, Element, read_elements

__all__ = [
    "ACTION_PREFIX",
    "CONDITION_PREFIX",
    "MAIN_TREE_ID",
    "BtCppXmlError",
    "from_btcpp_xml",
    "leaf_ids",
    "render_xml",
    "to_btcpp_xml",
]

MAIN_TREE_ID = "MainTree"
ACTION_PREFIX = "action."
CONDITION_PREFIX = "condition."
_PREFIX = {Kind.ACTION: ACTION_PREFIX, Kind.CONDITION: CONDITION_PREFIX}

_FALLBACKS = frozenset({"ReactiveFallback", "Fallback"})
_SEQUENCES = frozenset({"ReactiveSequence", "Sequence"})
_INVERTER = "Inverter"
_GENERIC = frozenset({"Action", "Condition", "Control", "Decorator", "SubTree"})
# IDs BehaviorTree.CPP 4.8.2 registers itself (probed: registering them again fails), plus a
# few registered only in some builds or versions. A leaf with such a name gets a prefix.
_BUILTINS = frozenset({
    "AlwaysFailure", "AlwaysSuccess", "AsyncFallback", "AsyncSequence", "Delay", "Fallback",
    "ForceFailure", "ForceSuccess", "IfThenElse", "Inverter", "KeepRunningUntilFailure",
    "LoopBool", "LoopDouble", "LoopInt", "LoopString", "ManualSelector", "Parallel",
    "ParallelAll", "Precondition", "ReactiveFallback", "ReactiveSequence", "Repeat",
    "RetryUntilSuccessful", "RunOnce", "Script", "ScriptCondition", "Sequence",
    "SequenceStar", "SequenceWithMemory", "SetBlackboard", "SkipUnlessUpdated", "Sleep",
    "SubTree", "Switch2", "Switch3", "Switch4", "Switch5", "Switch6", "Timeout", "TryCatch",
    "UnsetBlackboard", "WaitValueUpdate", "WasEntryUpdated", "WhileDoElse",
})
_RESERVED = _BUILTINS | _GENERIC | {"root", "BehaviorTree", "TreeNodesModel", "include"}
# attributes that carry no behaviour: the instance name and editor metadata
_HARMLESS_ATTRS = frozenset({"name", "_description", "_uid", "_fullpath"})
_NAME_RE = re.compile(rf"^{NAME_PATTERN}$")
_TOO_DEEP = f"nesting deeper than {MAX_DEPTH} levels: a tree has at most {MAX_DEPTH}"


# --- leaf IDs ------------------------------------------------------------------------------
def _needs_prefix(name: str) -> bool:
    return (
        not (name[0].isalpha() or name[0] == "_")
        or name in _RESERVED
        or name.startswith((ACTION_PREFIX, CONDITION_PREFIX))
    )


def leaf_ids(tree: Tree) -> dict[tuple[Kind, str], str]:
    """The BehaviorTree.CPP registration ID of every (kind, name) leaf of ``tree``."""
    actions = tree.leaf_names(Kind.ACTION)
    conditions = tree.leaf_names(Kind.CONDITION)
    both = actions & conditions
    ids: dict[tuple[Kind, str], str] = {}
    for kind, names in ((Kind.ACTION, actions), (Kind.CONDITION, conditions)):
        for name in sorted(names):
            plain = name not in both and not _needs_prefix(name)
            ids[(kind, name)] = name if plain else _PREFIX[kind] + name
    return ids


def _decode_id(node_id: str) -> tuple[Kind | None, str]:
    """The kind a prefix announces (or None) and the leaf name behind it."""
    for kind, prefix in _PREFIX.items():
        if node_id.startswith(prefix):
            return kind, node_id[len(prefix):]
    return None, node_id


# --- export --------------------------------------------------------------------------------
_TAGS = {Kind.FALLBACK: "ReactiveFallback", Kind.SEQUENCE: "ReactiveSequence",
         Kind.NOT: _INVERTER}


def _render_nodes(tree: Tree, ids: dict[tuple[Kind, str], str], indent: int,
                  instance_name: Callable[[Path], str] | None) -> list[str]:
    """The tree's elements, one per line, in pre-order (no recursion)."""
    lines: list[str] = []
    open_tags: list[tuple[int, str]] = []  # (level, tag) of the elements not yet closed
    for path, node in tree.nodes():
        level = len(path)
        while open_tags and open_tags[-1][0] >= level:
            lvl, tag = open_tags.pop()
            lines.append(f"{'  ' * (indent + lvl)}</{tag}>")
        pad = "  " * (indent + level)
        kind = node.kind
        if kind.is_leaf:
            extra = "" if instance_name is None else f" name={quoteattr(instance_name(path))}"
            lines.append(f"{pad}<{ids[(kind, node.name)]}{extra}/>")
        else:
            lines.append(f"{pad}<{_TAGS[kind]}>")
            open_tags.append((level, _TAGS[kind]))
    while open_tags:
        lvl, tag = open_tags.pop()
        lines.append(f"{'  ' * (indent + lvl)}</{tag}>")
    return lines


def render_xml(tree: Tree, instance_name: Callable[[Path], str] | None = None) -> str:
    ids = leaf_ids(tree)
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<root BTCPP_format="4" main_tree_to_execute="{MAIN_TREE_ID}">',
        f'  <BehaviorTree ID="{MAIN_TREE_ID}">',
        *_render_nodes(tree, ids, 2, instance_name),
        "  </BehaviorTree>",
        "  <TreeNodesModel>",
    ]
    for kind in (Kind.ACTION, Kind.CONDITION):
        element = "Action" if kind is Kind.ACTION else "Condition"
        lines += [f"    <{element} ID={quoteattr(i)}/>" for (k, _), i in ids.items() if k is kind]
    lines += ["  </TreeNodesModel>", "</root>", ""]
    return "\n".join(lines)


def to_btcpp_xml(tree: Tree) -> str:
    """``tree`` as BehaviorTree.CPP v4 XML with a ``<TreeNodesModel>`` (loads in Groot2).

    See the module docstring for the element choices and the leaf ID mapping.
    """
    return render_xml(tree)


# --- import ------------------------------------------------------------------------------
class _Importer:
    def __init__(self, source: str | None):
        self.source = source
        self.model: dict[str, tuple[str, int]] = {}  # ID -> (declared element, line)

    def error(self, message: str, element: Element) -> BtCppXmlError:
        return BtCppXmlError(message, element.line, element.tag, self.source)

    def document(self, root: Element) -> Tree:
        if root.tag != "root":
            raise self.error("the document element must be <root BTCPP_format=\"4\">", root)
        fmt = root.attrs.get("BTCPP_format")
        if fmt is not None and fmt != "4":
            raise self.error(f"BTCPP_format={fmt!r} is not supported: expected \"4\"", root)
        trees: list[Element] = []
        models: list[Element] = []
        for child in root.children:
            if child.tag == "BehaviorTree":
                trees.append(child)
            elif child.tag == "TreeNodesModel":
                models.append(child)
            elif child.tag == "include":
                raise self.error("includes are not supported: inline the trees", child)
            else:
                raise self.error("unexpected element in <root>: expected <BehaviorTree> "
                                 "and <TreeNodesModel>", child)
        if len(models) > 1:
            raise self.error("only one <TreeNodesModel> is allowed", models[1])
        if models:
            self.read_model(models[0])
        if not trees:
            raise self.error("no <BehaviorTree> in the document", root)
        if len(trees) > 1:
            raise self.error("only one <BehaviorTree> is supported (bt_search trees have no "
                             "subtrees)", trees[1])
        tree = trees[0]
        main = root.attrs.get("main_tree_to_execute")
        if main is not None and tree.attrs.get("ID") != main:
            raise self.error(f"main_tree_to_execute={main!r} names no <BehaviorTree> here",
                             root)
        self.check_attrs(tree, {"ID", "_description"})
        if len(tree.children) != 1:
            raise self.error(f"a <BehaviorTree> needs exactly one child, got "
                             f"{len(tree.children)}", tree)
        return self.tree(tree.children[0])

    def read_model(self, model: Element) -> None:
        self.check_attrs(model, set())
        for entry in model.children:
            if entry.tag not in _GENERIC:
                raise self.error("unexpected element in <TreeNodesModel>: expected <Action>, "
                                 "<Condition>, <Control>, <Decorator> or <SubTree>", entry)
            node_id = entry.attrs.get("ID")
            if not node_id:
                raise self.error("the attribute ID is required", entry)
            previous = self.model.get(node_id)
            if previous is not None and previous[0] != entry.tag:
                raise self.error(f"ID {node_id!r} is declared as <{previous[0]}> on line "
                                 f"{previous[1]} too", entry)
            self.model[node_id] = (entry.tag, entry.line)

    def check_attrs(self, element: Element, allowed: set[str]) -> None:
        for key, value in element.attrs.items():
            if key in allowed or key in _HARMLESS_ATTRS:
                continue
            if key.startswith("_"):
                what = "a pre/post-condition or special attribute"
            else:
                what = "a port (blackboard entries and ports)"
            raise self.error(f"attribute {key}={value!r} is {what}, which bt_search trees "
                             "cannot represent", element)

    def tree(self, top: Element) -> Tree:
        """The tree below ``top``, built children first without recursion."""
        first = self.node(top)
        if isinstance(first, Tree):
            return first
        # (element, its kind, its remaining children, its children built so far)
        stack = [(top, first, iter(top.children), list[Tree]())]
        while True:
            element, kind, rest, built = stack[-1]
            for child in rest:
                node = self.node(child)
                if isinstance(node, Tree):
                    built.append(node)
                else:
                    stack.append((child, node, iter(child.children), []))
                    break
            else:
                stack.pop()
                made = self.inverter(element, built[0]) if kind is Kind.NOT else Tree(
                    kind, "", tuple(built))
                if not stack:
                    return made
                stack[-1][3].append(made)

    def node(self, element: Element) -> Tree | Kind:
        """A leaf's tree, or the kind of a control node or Inverter (its children to come)."""
        tag = element.tag
        if tag in _GENERIC:
            node_id = element.attrs.get("ID")
            if not node_id:
                raise self.error("the attribute ID is required", element)
            if tag == "SubTree":
                raise self.error(f"subtree {node_id!r}: subtrees are not supported", element)
        elif "ID" in element.attrs:
            raise self.error("the attribute ID is only allowed on the generic elements "
                             "<Action>, <Condition>, <Control>, <Decorator>, <SubTree>",
                             element)
        else:
            node_id = tag
        is_leaf = tag in ("Action", "Condition") or (
            tag not in _GENERIC and node_id not in _BUILTINS)
        if is_leaf and node_id in _BUILTINS:
            raise self.error(f"ID {node_id!r} is a BehaviorTree.CPP built-in node, not a "
                             f"custom {tag.lower()}", element)
        supported = _FALLBACKS | _SEQUENCES | {_INVERTER}
        if not is_leaf and node_id not in supported:
            if node_id in _BUILTINS:
                raise self.error(f"{node_id} is not supported: bt_search trees use "
                                 "ReactiveFallback/Fallback, ReactiveSequence/Sequence, "
                                 "Inverter over a condition, actions and conditions", element)
            raise self.error(f"custom {tag.lower()} node {node_id!r} is not supported",
                             element)
        self.check_attrs(element, {"ID"} if tag in _GENERIC else set())
        if is_leaf:
            return self.leaf(element, node_id, tag if tag in _GENERIC else None)
        if node_id == _INVERTER:
            if len(element.children) != 1:
                raise self.error(f"an Inverter needs exactly one child, got "
                                 f"{len(element.children)}", element)
            return Kind.NOT
        if not element.children:
            raise self.error(f"{node_id} needs at least one child", element)
        return Kind.FALLBACK if node_id in _FALLBACKS else Kind.SEQUENCE

    def inverter(self, element: Element, child: Tree) -> Tree:
        if child.kind is not Kind.CONDITION:
            what = "an action" if child.kind is Kind.ACTION else "a control node"
            raise self.error(f"an Inverter over {what} (<{element.children[0].tag}> on line "
                             f"{element.children[0].line}) cannot be represented: bt_search's "
                             "'!' takes exactly one condition", element)
        return Tree(Kind.NOT, "", (child,))

    def leaf(self, element: Element, node_id: str, generic: str | None) -> Tree:
        if element.children:
            raise self.error(f"leaf {node_id!r} must not have children", element)
        declared = self.model.get(node_id, (None, 0))[0]
        if declared in ("Control", "Decorator", "SubTree"):
            raise self.error(f"{node_id!r} is declared as <{declared}> in the "
                             "<TreeNodesModel>: not supported", element)
        if generic is not None and declared is not None and declared != generic:
            raise self.error(f"{node_id!r} is <{generic}> here but <{declared}> in the "
                             "<TreeNodesModel>", element)
        prefixed, name = _decode_id(node_id)
        given = generic or declared
        kind = prefixed or (None if given is None else
                            Kind.ACTION if given == "Action" else Kind.CONDITION)
        if kind is None:
            raise self.error(f"unknown node {node_id!r}: declare it in the <TreeNodesModel> as "
                             f"<Action ID=\"{node_id}\"/> or <Condition ID=\"{node_id}\"/>",
                             element)
        if prefixed is not None and given is not None and given != (
                "Action" if prefixed is Kind.ACTION else "Condition"):
            raise self.error(f"ID {node_id!r} names a {prefixed.value} but is declared as "
                             f"<{given}>", element)
        if not _NAME_RE.match(name):
            raise self.error(f"{name!r} is not a valid bt_search leaf name (expected "
                             f"{NAME_PATTERN})", element)
        return Tree(kind, name)


def from_btcpp_xml(text: str, source: str | None = None) -> Tree:
    """Parse BehaviorTree.CPP v4 XML into a tree (the inverse of :func:`to_btcpp_xml`).

    Accepts ``ReactiveFallback``/``Fallback`` (fallback), ``ReactiveSequence``/``Sequence``
    (sequence; note that a plain ``Sequence``/``Fallback`` resumes at its running child in
    BehaviorTree.CPP, while ours restarts every tick), ``Inverter`` over a condition (not),
    and leaves as ``<ID/>`` or ``<Action ID=.../>``/``<Condition ID=.../>``; the
    ``<TreeNodesModel>`` (or an ``action.``/``condition.`` ID prefix) tells actions from
    conditions. Instance names and editor metadata attributes are ignored. Everything else
    raises :class:`BtCppXmlError` naming the element and its line (``source``, a file name,
    is prefixed). DTDs and entities are refused outright.
    """
    return _Importer(source).document(read_elements(text, source, MAX_DEPTH + 2, _TOO_DEEP))
