"""Words of the behavior-tree grammar: sentential forms as tuples of symbols, and productions.

Words are tuples of symbols (strings). Terminals are the tree's own tokens: ``?``, ``->``,
``!``, ``(``, ``)``, ``[a]``, ``(c)``; a shortcut subtree ``z`` is one terminal symbol
``{<canonical text>}``. Non-terminals are written ``<name>`` or ``<name|g>`` for group index
``g`` (see :mod:`bt_search.grammar.core` for the names). Everything here reads words only:
it knows no grammar, so the grammar and its rollouts can both build on it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from bt_search.tree.model import Tree

Word = tuple[str, ...]

START = "<S>"
"""The start symbol."""

LEVEL1 = frozenset({"<S>", "<s>", "<s+>"})
"""Non-terminals whose right-hand sides start separate level-1 subtrees."""

DEFAULT_SYMBOL = "<A*>"
"""The non-terminal of the default subtree (right-most, outside every level-1 context)."""


@dataclass(frozen=True, slots=True)
class Production:
    """One rule ``lhs -> rhs``, number ``index`` of its grammar. ``group`` is the group whose
    symbols it derives (-1: none), ``leaf`` the action/condition terminal it places, if any,
    and ``shortcut`` whether it is an ``s -> z`` shortcut production."""

    index: int
    lhs: str
    rhs: Word
    group: int = -1
    leaf: str | None = None
    shortcut: bool = False

    def __str__(self) -> str:
        return f"{self.lhs} -> {' '.join(self.rhs)}"


Application = tuple[int, Production]
"""A production applied at a position of a word."""


def is_nonterminal(symbol: str) -> bool:
    return symbol[0] == "<"


def in_subtree_context(symbol: str) -> bool:
    """Is ``symbol`` a non-terminal inside a level-1 subtree, where the context rules of the
    structured grammar (distinct leaves, enough resources) apply? Only Table I's own
    group symbols (``<name|g>``) are: a declared grammar's non-terminals carry no ``|``."""
    return symbol[0] == "<" and "|" in symbol


def item_end(word: Sequence[str], pos: int) -> int:
    """The end (exclusive) of the item starting at ``word[pos]``: past the matching ``)`` for a
    composite or decorator (``?``, ``->``, ``!``), else ``pos + 1`` (a leaf, a shortcut or a
    non-terminal). Brackets are always balanced in a word: productions add them in pairs."""
    if word[pos] not in ("->", "?", "!"):
        return pos + 1
    depth = 0
    for k in range(pos + 1, len(word)):
        s = word[k]
        if s == "(":
            depth += 1
        elif s == ")":
            depth -= 1
            if depth == 0:
                return k + 1
    return len(word)


def subtree_span(word: Sequence[str], i: int) -> tuple[int, int]:
    """Bounds [start, end) of the level-1 subtree of ``word`` (a root ``op ( ... )``) that
    holds position ``i``; ValueError if ``i`` is in none."""
    pos = 2
    n = len(word) - 1
    while pos < n:
        end = item_end(word, pos)
        if pos <= i < end:
            return pos, end
        pos = end
    raise ValueError(f"position {i} is not inside a level-1 subtree of {' '.join(word)}")


def leading_items(word: Sequence[str]) -> list[str]:
    """The complete (non-terminal free) level-1 items at the start of ``word``'s root list,
    each as its symbols joined by spaces; empty before the root is derived."""
    n = len(word)
    if n < 2 or word[0][0] == "<" or word[1] != "(":
        return []
    out: list[str] = []
    k = 2
    while k < n:
        s = word[k]
        if s == ")" or s[0] == "<":
            break
        end = item_end(word, k)
        if any(t[0] == "<" for t in word[k:end]):
            break
        out.append(" ".join(word[k:end]))
        k = end
    return out


def root_items(out: Sequence[str]) -> list[str]:
    """The complete level-1 items of a left-most partial word ``? ( item item ...`` as
    shortcut symbols (a derived item is written as the shortcut of its text)."""
    return [z if z[0] == "{" else "{" + z + "}" for z in leading_items(out)]


def shortcut_symbol(tree: Tree) -> str:
    """The terminal symbol ``{<canonical text>}`` of a shortcut subtree."""
    return "{" + str(tree) + "}"


def word_text(word: Sequence[str]) -> str:
    """The canonical tree text of a terminal word (shortcuts spelled out)."""
    return " ".join(s[1:-1] if s[0] == "{" else s for s in word)


def word_tokens(text: str) -> Word:
    """The terminal word of a canonical tree text."""
    return tuple(text.split(" "))
