"""Resource counts of level-1 subtrees: what the structured grammar's context rules check.

Each symbol inside a level-1 subtree needs some of its group's distinct leaves before the
subtree is finished: :func:`symbol_counts` says how many, as ``(actions, conditions,
f-like, l1-like)``; :func:`feasible` says whether a subtree needing that much can still be
finished, so that no derivation dead-ends.
"""

from __future__ import annotations

Counts = tuple[int, int, int, int]
"""Needs of a symbol or subtree: (actions, conditions, fallbacks ``f``, ``l1`` symbols)."""

ZERO: Counts = (0, 0, 0, 0)


def symbol_counts(symbol: str, single_action_subtrees: bool) -> Counts:
    """The needs of one symbol of the structured grammar (``ZERO`` for symbols outside the
    level-1 subtrees and for structure tokens); ``sg`` needs an action when subtrees of one
    action exist (``single_action_subtrees``), else a fallback."""
    s = symbol
    if s[0] == "[":
        return (1, 0, 0, 0)
    if s[0] == "(" and len(s) > 1:
        return (0, 1, 0, 0)
    if s[0] != "<" or "|" not in s:
        return ZERO
    kind = s[1:s.index("|")]
    if kind in ("A", "r1", "r2"):
        return (1, 0, 0, 0)
    if kind in ("C", "Cv", "l2"):
        return (0, 1, 0, 0)
    if kind == "f":
        return (0, 0, 1, 0)
    if kind == "l1":
        return (0, 0, 0, 1)
    if kind == "sg":
        return (1, 0, 0, 0) if single_action_subtrees else (0, 0, 1, 0)
    return ZERO


def add(a: Counts, b: Counts) -> Counts:
    """Element-wise sum of two counts."""
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3])


def feasible(a: int, c: int, f: int, ell: int, n_a: int, n_c: int) -> bool:
    """Can a subtree needing ``a`` actions, ``c`` conditions, ``f`` fallbacks (each: 2 actions,
    or 1 action and 1 condition) and ``ell`` l1 symbols (each: 1 condition, or 2 actions) be
    finished with ``n_a`` distinct actions and ``n_c`` distinct conditions?"""
    spare = n_c - c
    if spare < 0:
        return False
    y = ell if ell < spare else spare
    x = min(f, spare - y)
    return a + 2 * f - x + 2 * (ell - y) <= n_a
