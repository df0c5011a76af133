"""Behavior trees as immutable values, and their canonical text form.

Node kinds: fallback ``?``, sequence ``->``, not-decorator ``!`` (exactly one condition
child), action ``[name]`` and condition ``(name)``; ``(`` goes down a level and ``)`` up.
The canonical text uses single spaces, as in the paper and the authors' code::

    ? ( -> ( (mine_found) ? ( ! ( (is_armed) ) [disarm] ) ) -> ( [coverage] ) )

``parse`` also accepts ``<!>`` for ``!`` (the authors' spelling). ``str(tree)`` gives the
canonical text, ``parse(str(t)) == t``; the text is the cache key and the file format.

Every node has a stable *path*: the tuple of child indices from the root (``()`` is the
root). Activation tracking, reconstruction (b') and pictures use paths.

A tree has at most :data:`MAX_DEPTH` levels: the constructors refuse deeper ones
(``ValueError``) and :func:`parse` names where the text goes too deep (``TreeSyntaxError``);
every runtime, drawing and export handles any tree within the limit.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from enum import Enum

from bt_search.errors import TreeSyntaxError

Path = tuple[int, ...]

NAME_PATTERN = r"[A-Za-z0-9_][A-Za-z0-9_.\-]*"
MAX_DEPTH = 256
"""The most levels a tree may have (a leaf alone is one level). Every runtime handles it
within Python's default recursion limit, and its BehaviorTree.CPP XML stays within the
engine's XML nesting limit (500 elements)."""
_NAME_RE = re.compile(rf"^{NAME_PATTERN}$")


class Kind(str, Enum):
    """The five node kinds of the paper's behavior trees."""

    FALLBACK = "?"
    SEQUENCE = "->"
    NOT = "!"
    ACTION = "action"
    CONDITION = "condition"

    @property
    def is_composite(self) -> bool:
        return self in (Kind.FALLBACK, Kind.SEQUENCE)

    @property
    def is_leaf(self) -> bool:
        return self in (Kind.ACTION, Kind.CONDITION)


@dataclass(frozen=True, eq=False, repr=False)
class Tree:
    """One node of a behavior tree (and the subtree below it). Immutable and hashable.

    Build nodes with :func:`fallback`, :func:`sequence`, :func:`not_`, :func:`action`,
    :func:`condition`, or :func:`parse`. Equality and hashing use the canonical text.
    """

    kind: Kind
    name: str = ""
    children: tuple[Tree, ...] = ()
    _text: str = field(default="", compare=False)
    _depth: int = field(default=1, compare=False)

    def __post_init__(self) -> None:
        kind = self.kind
        if kind.is_leaf:
            if self.children:
                raise ValueError(f"a {kind.value} has no children")
            if not _NAME_RE.match(self.name):
                raise ValueError(f"bad {kind.value} name {self.name!r}: expected {NAME_PATTERN}")
        elif kind is Kind.NOT:
            if len(self.children) != 1 or self.children[0].kind is not Kind.CONDITION:
                raise ValueError("a not-decorator '!' has exactly one condition child")
        elif not self.children:
            raise ValueError(f"a {'fallback' if kind is Kind.FALLBACK else 'sequence'} "
                             "needs at least one child")
        if self.children:
            depth = 1 + max([c._depth for c in self.children])
            if depth > MAX_DEPTH:
                raise ValueError(f"a tree has at most {MAX_DEPTH} levels, this one {depth}")
            object.__setattr__(self, "_depth", depth)
        object.__setattr__(self, "_text", _format(self))

    # --- value semantics -------------------------------------------------------------
    def __str__(self) -> str:
        return self._text

    def __repr__(self) -> str:
        return f"parse({self._text!r})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Tree) and other._text == self._text

    def __hash__(self) -> int:
        return hash(self._text)

    # --- structure ---------------------------------------------------------------------
    def nodes(self) -> Iterator[tuple[Path, Tree]]:
        """All nodes with their paths, in pre-order (tick order)."""
        stack: list[tuple[Path, Tree]] = [((), self)]
        while stack:
            path, node = stack.pop()
            yield path, node
            for i in range(len(node.children) - 1, -1, -1):
                stack.append(((*path, i), node.children[i]))

    def at(self, path: Path) -> Tree:
        """The node at ``path``."""
        node = self
        for i in path:
            node = node.children[i]
        return node

    def size(self) -> int:
        """Number of nodes."""
        return sum(1 for _ in self.nodes())

    def depth(self) -> int:
        """Number of levels (a leaf has depth 1)."""
        return self._depth

    def leaf_names(self, kind: Kind) -> set[str]:
        """Names of every action (or condition) in the tree."""
        return {n.name for _, n in self.nodes() if n.kind is kind}

    def prune(self, keep: Iterable[Path]) -> Tree:
        """The tree restricted to the nodes in ``keep`` (the reconstructed tree b').

        ``keep`` must be closed under taking parents, as every set of ticked nodes is (a
        node is ticked only by its parent). A composite keeps its kept children in order.
        """
        kept = set(keep)
        if () not in kept:
            raise ValueError("the root was never activated")
        return _prune(self, kept)


def _whole(node: Tree) -> bool:
    """Kept as it is by pruning: a leaf, or a not-decorator (with its one condition)."""
    return not node.children or node.kind is Kind.NOT


def _prune(root: Tree, kept: set[Path]) -> Tree:
    if _whole(root):
        return root
    # depth-first without recursion: (node, path, its remaining children, kept ones built)
    stack: list[tuple[Tree, Path, Iterator[tuple[int, Tree]], list[Tree]]] = [
        (root, (), iter(enumerate(root.children)), [])]
    while True:
        node, path, rest, built = stack[-1]
        for i, child in rest:
            cpath = (*path, i)
            if cpath not in kept:
                continue
            if _whole(child):
                built.append(child)
            else:
                stack.append((child, cpath, iter(enumerate(child.children)), []))
                break
        else:
            stack.pop()
            if not built:
                raise ValueError(f"node at {path} was activated but none of its children")
            pruned = Tree(node.kind, node.name, tuple(built))
            if not stack:
                return pruned
            stack[-1][3].append(pruned)


def _format(node: Tree) -> str:
    kind = node.kind
    if kind is Kind.ACTION:
        return f"[{node.name}]"
    if kind is Kind.CONDITION:
        return f"({node.name})"
    inner = " ".join(c._text for c in node.children)
    return f"{kind.value} ( {inner} )"


# --- constructors --------------------------------------------------------------------------
def fallback(*children: Tree) -> Tree:
    return Tree(Kind.FALLBACK, "", tuple(children))


def sequence(*children: Tree) -> Tree:
    return Tree(Kind.SEQUENCE, "", tuple(children))


def not_(child: Tree) -> Tree:
    return Tree(Kind.NOT, "", (child,))


def action(name: str) -> Tree:
    return Tree(Kind.ACTION, name)


def condition(name: str) -> Tree:
    return Tree(Kind.CONDITION, name)


# --- level-1 subtrees ----------------------------------------------------------------------
def split_subtrees(tree: Tree) -> tuple[Tree, ...]:
    """The level-1 subtrees (children of the root fallback); a non-fallback root is one."""
    if tree.kind is Kind.FALLBACK:
        return tree.children
    return (tree,)


def join_subtrees(subtrees: Iterable[Tree]) -> Tree:
    """A fallback root over the given level-1 subtrees (inverse of :func:`split_subtrees`)."""
    return fallback(*subtrees)


# --- parsing -------------------------------------------------------------------------------
_TOKEN_RE = re.compile(
    rf"\s*(?:(?P<action>\[{NAME_PATTERN}\])|(?P<condition>\({NAME_PATTERN}\))"
    r"|(?P<op><!>|->|\?|!)|(?P<open>\()|(?P<close>\))|(?P<bad>\S+))"
)


def _tokens(text: str) -> list[tuple[str, str, int]]:
    out = []
    for m in _TOKEN_RE.finditer(text):
        kind = m.lastgroup
        if kind is None:  # trailing white space
            continue
        out.append((kind, m.group(kind), m.start(kind)))
    return out


_LEAVES: dict[str, Tree] = {}
"""Leaf nodes by token: trees are immutable, so parsing shares them (a learning run parses
tens of thousands of trees over a few dozen leaves)."""
_MAX_LEAVES = 100_000


def parse(text: str, source: str | None = None) -> Tree:
    """Parse tree text (the paper's notation). Errors name the position and the token.

    ``source`` (a file name) is prefixed to error messages. Text nesting deeper than
    :data:`MAX_DEPTH` levels is refused. The parser keeps its own stack (no recursion).
    """
    tokens = _tokens(text)
    if not tokens:
        raise TreeSyntaxError("empty tree text: expected a node such as '? ( ... )'", 0, source)
    n = len(tokens)
    pos = 0
    open_nodes: list[tuple[str, int, list[Tree]]] = []  # (operator, its position, children)

    def fail(msg: str, at: int | None = None) -> TreeSyntaxError:
        if at is None:
            at = tokens[pos][2] if pos < n else len(text)
        return TreeSyntaxError(msg, at, source)

    while True:
        if pos >= n:
            if open_nodes:
                op, at, _ = open_nodes[-1]
                raise fail(f"unbalanced brackets: '(' opened after {op!r} at position {at} is "
                           "never closed")
            raise fail("unexpected end of text: expected a node")
        kind, tok, at = tokens[pos]
        pos += 1
        if kind == "close" and open_nodes:
            op, op_at, children = open_nodes.pop()
            node = _composite(op, op_at, children, source)
        elif kind == "action" or kind == "condition":
            node = _leaf(kind, tok)
        elif kind == "bad":
            raise fail(f"unexpected token {tok!r}: expected '?', '->', '!', '[action]', "
                       "'(condition)', '(' or ')'", at)
        elif kind != "op":
            raise fail(f"unexpected {tok!r}: expected a node ('?', '->', '!', '[action]' or "
                       "'(condition)')", at)
        else:
            if pos >= n or tokens[pos][0] != "open":
                raise fail(f"expected '(' after {tok!r}")
            pos += 1
            if len(open_nodes) + 1 >= MAX_DEPTH:  # its children would be past the limit
                raise fail(f"nesting deeper than {MAX_DEPTH} levels: a tree has at most "
                           f"{MAX_DEPTH}", at)
            open_nodes.append((tok, at, []))
            continue
        if not open_nodes:
            break
        open_nodes[-1][2].append(node)
    if pos != n:
        kind, tok, at = tokens[pos]
        what = "unbalanced brackets: extra ')'" if kind == "close" else f"unexpected {tok!r}"
        raise fail(f"{what} after the end of the tree", at)
    return node


def _leaf(kind: str, tok: str) -> Tree:
    leaf = _LEAVES.get(tok)
    if leaf is None:
        leaf = action(tok[1:-1]) if kind == "action" else condition(tok[1:-1])
        if len(_LEAVES) < _MAX_LEAVES:
            _LEAVES[tok] = leaf
    return leaf


def _composite(op: str, at: int, children: list[Tree], source: str | None) -> Tree:
    """The node an operator and its bracketed children make; errors name the operator."""
    if op in ("!", "<!>"):
        if len(children) != 1 or children[0].kind is not Kind.CONDITION:
            raise TreeSyntaxError("a not-decorator '!' takes exactly one condition child, "
                                  "e.g. '! ( (is_armed) )'", at, source)
        return not_(children[0])
    if not children:
        raise TreeSyntaxError(f"{op!r} needs at least one child", at, source)
    return Tree(Kind(op), "", tuple(children))
