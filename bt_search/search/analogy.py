"""Analogous groups and the subtree one group's work suggests for another's.

Two groups are **analogous** when they list as many actions as each other and as many
conditions: pick-and-place's ``fetch0`` and ``fetch1`` (``localise, up, tuck, move_pick0,
down, pick`` and ``localise, up, tuck, move_pick1, down, pick``; ``have_block, cube0_placed,
task_done`` and ``have_block, cube1_placed, task_done``). Position by position, each leaf
of one stands for the leaf of the other (``move_pick0`` for ``move_pick1``, ``cube0_placed``
for ``cube1_placed``; a leaf both list at one place stands for itself). A subtree learned for
one such group (a delivered cube's job) then suggests its analogue for the other (the next
cube's job), which a search that has to find that job whole, leaf by leaf, reaches late or
never (docs/results/pickplace-grammar/README.md: the k-cube plateaus).

The rule is the scenario's own data: which groups it declares, in which order it lists
their leaves. Groups of different sizes have no analogue; a scenario whose same-size groups
are not alike gets proposals that the search evaluates and drops.
"""

from __future__ import annotations

from collections.abc import Sequence

from bt_search.grammar.groups import Group
from bt_search.tree.model import Kind, Tree, join_subtrees, split_subtrees

Renaming = tuple[dict[str, str], dict[str, str]]
"""(actions, conditions): each leaf name of one group that another names otherwise, to that
name."""


def renamings(groups: Sequence[Group]) -> list[Renaming]:
    """One renaming per ordered pair of analogous groups (module docstring), in the groups'
    order; pairs whose leaves all stand for themselves are left out."""
    out: list[Renaming] = []
    for g in groups:
        for h in groups:
            if g is h or len(g.actions) != len(h.actions) or len(g.conditions) != len(
                    h.conditions):
                continue
            acts = {a: b for a, b in zip(g.actions, h.actions, strict=True) if a != b}
            conds = {a: b for a, b in zip(g.conditions, h.conditions, strict=True) if a != b}
            if acts or conds:
                out.append((acts, conds))
    return out


def renamed(tree: Tree, renaming: Renaming) -> Tree:
    """``tree`` with its leaves renamed (the structure kept)."""
    acts, conds = renaming
    if tree.kind is Kind.ACTION:
        return Tree(Kind.ACTION, acts.get(tree.name, tree.name))
    if tree.kind is Kind.CONDITION:
        return Tree(Kind.CONDITION, conds.get(tree.name, tree.name))
    return Tree(tree.kind, tree.name, tuple(renamed(c, renaming) for c in tree.children))


def analogue_texts(tree: Tree, renamings_: Sequence[Renaming],
                   default_subtree: Tree | None = None) -> list[str]:
    """Every tree that is ``tree`` with the analogue of one of its level-1 subtrees (under
    one renaming) added at one place among them, the default subtree staying last; an
    analogue the tree already holds is not added again."""
    subs = list(split_subtrees(tree))
    tail = [subs.pop()] if default_subtree is not None and subs and subs[-1] == (
        default_subtree) else []
    have = set(subs)
    out: dict[str, None] = {}
    for z in subs:
        for r in renamings_:
            new = renamed(z, r)
            if new in have:
                continue
            for at in range(len(subs) + 1):
                out[str(join_subtrees([*subs[:at], new, *subs[at:], *tail]))] = None
    return list(out)
