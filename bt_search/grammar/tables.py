"""The production tables: Table I of the paper over groups, and the simplified grammar of
Sec. V-A. Each is a list of :data:`Rule` rows, in the order the grammar numbers them."""

from __future__ import annotations

from collections.abc import Sequence

from bt_search.errors import GrammarError
from bt_search.grammar.groups import Group
from bt_search.grammar.words import Word

Rule = tuple[str, Word, int, str | None, bool]
"""A production before numbering: (lhs, rhs, group, leaf placed or None, is a shortcut)."""


def check_groups(groups: Sequence[Group], default_action: str | None) -> None:
    """GrammarError unless there is a group, every group has an action and the default
    action (if any) is in some group."""
    if not groups:
        raise GrammarError("at least one group of actions and conditions is needed")
    for g in groups:
        if not g.actions:
            raise GrammarError(f"group {g.name!r} has no action: every subtree needs one")
    if default_action is not None and default_action not in {a for g in groups for a in g.actions}:
        raise GrammarError(f"default action {default_action!r} is in no group")


def table_i_rules(groups: Sequence[Group], default_action: str | None,
                  single_action_subtrees: bool) -> list[Rule]:
    """The productions of Table I over ``groups``, with the default subtree ``<A*>`` if
    ``default_action`` is given and ``sg -> -> ( A )`` if ``single_action_subtrees``."""
    check_groups(groups, default_action)
    rules: list[Rule] = []

    def rule(lhs: str, rhs: str, g: int = -1, leaf: str | None = None) -> None:
        rules.append((lhs, tuple(rhs.split()), g, leaf, False))

    if default_action is not None:
        rule("<S>", "? ( <s> <s+> <A*> )")
        rule("<A*>", f"-> ( [{default_action}] )")
    else:
        rule("<S>", "? ( <s> <s+> )")
    rule("<s+>", "<s> <s+>")
    rule("<s+>", "<s>")
    for g, group in enumerate(groups):
        A, C, Cv = f"<A|{g}>", f"<C|{g}>", f"<Cv|{g}>"
        f, r1, l1, r2, l2 = (f"<{n}|{g}>" for n in ("f", "r1", "l1", "r2", "l2"))
        sg = f"<sg|{g}>"
        rule("<s>", sg, g)
        rule(sg, f"-> ( {A} {r1} )", g)
        rule(sg, f"-> ( {f} {r1} )", g)
        rule(sg, f"-> ( {l1} {A} )", g)
        rule(sg, f"-> ( {l1} {f} )", g)
        if single_action_subtrees:
            rule(sg, f"-> ( {A} )", g)
        rule(r1, f"{f} {r1}", g)
        rule(r1, f, g)
        rule(r1, f"{A} {r1}", g)
        rule(r1, A, g)
        rule(l1, f"{l1} {f}", g)
        rule(l1, f, g)
        rule(l1, f"{l1} {Cv}", g)
        rule(l1, Cv, g)
        rule(f, f"? ( {A} {r2} )", g)
        rule(f, f"? ( {l2} {A} )", g)
        rule(r2, f"{A} {r2}", g)
        rule(r2, A, g)
        rule(l2, f"{l2} {Cv}", g)
        rule(l2, Cv, g)
        rule(Cv, C, g)
        rule(Cv, f"! ( {C} )", g)
        for a in group.actions:
            rule(A, f"[{a}]", g, f"[{a}]")
        for c in group.conditions:
            rule(C, f"({c})", g, f"({c})")
    return rules


def simplified_rules(actions: Sequence[str], conditions: Sequence[str]) -> list[Rule]:
    """The productions of the simplified grammar (no structure, no groups, no default)."""
    check_groups((Group("all", tuple(actions), tuple(conditions)),), None)
    rules: list[Rule] = [
        ("<S>", ("?", "(", "<l>", "<r>", ")"), -1, None, False),
        ("<S>", ("->", "(", "<l>", "<r>", ")"), -1, None, False),
        ("<r>", ("<l>", "<r>"), -1, None, False),
        ("<r>", ("<l>",), -1, None, False),
        ("<l>", ("<S>",), -1, None, False),
    ]
    rules += [("<l>", (f"[{a}]",), -1, f"[{a}]", False) for a in actions]
    rules += [("<l>", (f"({c})",), -1, f"({c})", False) for c in conditions]
    return rules
