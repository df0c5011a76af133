"""The behavior-tree grammar of the paper's Table I, its variants, and derivations over it.

Words are tuples of symbols (strings). Terminals are the tree's own tokens: ``?``, ``->``,
``!``, ``(``, ``)``, ``[a]``, ``(c)``; a shortcut subtree ``z`` is one terminal symbol
``{<canonical text>}``. Non-terminals are written ``<name>`` or ``<name|g>`` for group index
``g``: ``<S>`` (start), ``<s>``, ``<s+>``, ``<A*>``, ``<sg|g>``, ``<f|g>``, ``<A|g>``,
``<C|g>``, ``<Cv|g>`` (the paper's C-check: a condition or its negation), ``<r1|g>``,
``<l1|g>``, ``<r2|g>``, ``<l2|g>``; the simplified grammar of Sec. V-A uses ``<S>``, ``<l>``,
``<r>``.

The structured grammar enforces the paper's constraints: conditions left of sibling actions
(by the r/l productions), one group per level-1 subtree (each ``<sg|g>`` derives only group
``g`` symbols), an action or condition at most once per level-1 subtree, and the right-most
subtree ``-> ( [a*] )`` when a default action exists. The last two are context conditions:
:meth:`Grammar.productions_at` filters productions that would repeat a leaf in its subtree,
or leave the subtree without enough distinct actions and conditions to finish (so every
derivation can always be completed), or push the word past ``max_length`` symbols (so
recursive rules terminate; when every option is too long the shortest are kept).

One addition to Table I, ``sg -> -> ( A )`` (``single_action_subtrees``, on by default): as
printed, Table I derives no subtree at all for a group with one action and no conditions
(the paper's g5-g7: random walk, shortest path, coverage), yet the paper's learned tree
(Fig. 3) replaces the default with such a subtree and *No Default* still finds good trees.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from bt_search.errors import GrammarError
from bt_search.grammar.groups import Group
from bt_search.grammar.rollout import DEFAULT_ROLLOUT, LEVEL1, Completer, RolloutPolicy, feasible
from bt_search.tree.model import Tree, parse

Word = tuple[str, ...]

START = "<S>"
VARIANTS = ("structured", "no_groups", "no_default", "no_structure")


@dataclass(frozen=True, slots=True)
class Production:
    """One rule ``lhs -> rhs``. ``leaf`` is the action/condition terminal it places, if any."""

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

# resource counts of a symbol inside a level-1 subtree: (actions, conditions, f-like, l1-like)
_ZERO = (0, 0, 0, 0)


def is_nonterminal(symbol: str) -> bool:
    return symbol[0] == "<"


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


def shortcut_symbol(tree: Tree) -> str:
    return "{" + str(tree) + "}"


def word_text(word: Sequence[str]) -> str:
    """The canonical tree text of a terminal word (shortcuts spelled out)."""
    return " ".join(s[1:-1] if s[0] == "{" else s for s in word)


class Grammar:
    """A formal grammar F = [T, N, P, S] over behavior trees. Immutable once built.

    Build one with :meth:`structured`, :meth:`no_structure` or :func:`make_grammar`; add
    shortcut productions with :meth:`with_shortcuts`.
    """

    def __init__(
        self,
        productions: Iterable[tuple[str, Word, int, str | None, bool]],
        groups: tuple[Group, ...],
        default_action: str | None,
        variant: str,
        max_length: int,
        single_action_subtrees: bool,
        shortcuts: tuple[Tree, ...] = (),
    ):
        self.groups = groups
        self.default_action = default_action
        self.variant = variant
        self.max_length = max_length
        self.single_action_subtrees = single_action_subtrees
        self.shortcuts = shortcuts
        self.structured_rules = variant != "no_structure"
        self.productions: tuple[Production, ...] = tuple(
            Production(i, lhs, rhs, g, leaf, sc)
            for i, (lhs, rhs, g, leaf, sc) in enumerate(productions)
        )
        by_lhs: dict[str, list[Production]] = {}
        for p in self.productions:
            by_lhs.setdefault(p.lhs, []).append(p)
        self._by_lhs = {k: tuple(v) for k, v in by_lhs.items()}
        self.nonterminals = frozenset(by_lhs)
        self.terminals = frozenset(
            s for p in self.productions for s in p.rhs if not is_nonterminal(s))
        self._minlen = self._min_lengths()
        self._counts = {s: self._symbol_counts(s) for p in self.productions
                        for s in (p.lhs, *p.rhs)}
        self._delta = {p.index: self._rhs_delta(p) for p in self.productions}
        self._len_delta = {p.index: sum(self._minlen.get(s, 1) for s in p.rhs)
                           - self._minlen[p.lhs] for p in self.productions}
        self._capacity = tuple((len(g.actions), len(g.conditions)) for g in groups)
        self._by_first: dict[str, list[Production]] = {}
        for p in self.productions:
            self._by_first.setdefault(p.rhs[0], []).append(p)

    # --- construction --------------------------------------------------------------------
    @classmethod
    def structured(cls, groups: Sequence[Group], default_action: str | None = None, *,
                   max_length: int = 160, single_action_subtrees: bool = True,
                   variant: str = "structured") -> Grammar:
        """The grammar of Table I over ``groups`` (with a default subtree if given)."""
        groups = tuple(groups)
        _check_groups(groups, default_action)
        rules: list[tuple[str, Word, int, str | None, bool]] = []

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
        return cls(rules, groups, default_action, variant, max_length, single_action_subtrees)

    @classmethod
    def no_structure(cls, actions: Sequence[str], conditions: Sequence[str], *,
                     max_length: int = 160) -> Grammar:
        """The simplified grammar of Sec. V-A (no structure, no groups, no default)."""
        group = Group("all", tuple(actions), tuple(conditions))
        _check_groups((group,), None)
        rules: list[tuple[str, Word, int, str | None, bool]] = [
            ("<S>", ("?", "(", "<l>", "<r>", ")"), -1, None, False),
            ("<S>", ("->", "(", "<l>", "<r>", ")"), -1, None, False),
            ("<r>", ("<l>", "<r>"), -1, None, False),
            ("<r>", ("<l>",), -1, None, False),
            ("<l>", ("<S>",), -1, None, False),
        ]
        rules += [("<l>", (f"[{a}]",), -1, f"[{a}]", False) for a in actions]
        rules += [("<l>", (f"({c})",), -1, f"({c})", False) for c in conditions]
        return cls(rules, (group,), None, "no_structure", max_length, False)

    def with_shortcuts(self, trees: Iterable[Tree]) -> Grammar:
        """This grammar plus ``s -> z`` for each shortcut subtree (Part 4; ``S -> z`` in the
        simplified grammar). Shortcuts already present are kept once, in order."""
        merged = list(self.shortcuts)
        seen = set(merged)
        for t in trees:
            if t not in seen:
                seen.add(t)
                merged.append(t)
        base: list[tuple[str, Word, int, str | None, bool]] = [
            (p.lhs, p.rhs, p.group, p.leaf, p.shortcut)
                for p in self.productions if not p.shortcut]
        lhs = "<s>" if self.structured_rules else "<S>"
        base += [(lhs, (shortcut_symbol(t),), -1, None, True) for t in merged]
        return Grammar(base, self.groups, self.default_action, self.variant, self.max_length,
                       self.single_action_subtrees, tuple(merged))

    # --- words ---------------------------------------------------------------------------
    @property
    def start(self) -> Word:
        return (START,)

    def is_terminal(self, word: Word) -> bool:
        return not any(s[0] == "<" for s in word)

    def min_length(self, word: Word) -> int:
        """Length of the shortest terminal word derivable from ``word``, ignoring context."""
        m = self._minlen
        return sum(m.get(s, 1) for s in word)

    def to_tree(self, word: Word) -> Tree:
        if not self.is_terminal(word):
            raise GrammarError(f"not a terminal word: {' '.join(word)}")
        return parse(word_text(word))

    def to_text(self, word: Word) -> str:
        return word_text(word)

    # --- productions in context ----------------------------------------------------------
    def productions_at(self, word: Word, i: int) -> list[Production]:
        """The productions applicable at position ``i`` of ``word`` (a non-terminal)."""
        options = self._by_lhs.get(word[i], ())
        if self.structured_rules and word[i] not in LEVEL1 and word[i] != "<A*>":
            start, end = self._span(word, i)
            counts = self._span_counts(word, start, end)
            span = word[start:end]
            ok = [p for p in options
                  if (p.leaf is None or p.leaf not in span) and self._feasible(counts, p)]
        else:
            ok = list(options)
        return self._within_length(ok, self.min_length(word))

    def applications(self, word: Word) -> list[Application]:
        """Every (position, production) applicable anywhere in ``word``, left to right."""
        return [(i, p) for i, s in enumerate(word) if s[0] == "<"
                for p in self.productions_at(word, i)]

    @staticmethod
    def apply(word: Word, i: int, production: Production) -> Word:
        if word[i] != production.lhs:
            raise ValueError(f"symbol {word[i]!r} at {i} is not {production.lhs!r}")
        return word[:i] + production.rhs + word[i + 1:]

    def backward(self, word: Word) -> list[tuple[Word, int, Production]]:
        """Every word that derives ``word`` in one applicable forward step, with that step."""
        out = []
        seen = set()
        for j, sym in enumerate(word):
            for p in self._by_first.get(sym, ()):
                n = len(p.rhs)
                if word[j:j + n] != p.rhs:
                    continue
                prev = (*word[:j], p.lhs, *word[j + n:])
                key = (prev, j, p.index)
                if key in seen:
                    continue
                seen.add(key)
                if p in self.productions_at(prev, j):
                    out.append((prev, j, p))
        return out

    def _within_length(self, options: list[Production], base: int) -> list[Production]:
        if not options:
            return options
        limit = self.max_length
        delta = self._len_delta
        short = [p for p in options if base + delta[p.index] <= limit]
        if short:
            return short
        best = min(delta[p.index] for p in options)
        return [p for p in options if delta[p.index] == best]

    def _span(self, word: Word, i: int) -> tuple[int, int]:
        """Bounds [start, end) of the level-1 subtree of ``word`` that holds position i."""
        pos = 2
        n = len(word) - 1
        while pos < n:
            end = item_end(word, pos)
            if pos <= i < end:
                return pos, end
            pos = end
        raise ValueError(f"position {i} is not inside a level-1 subtree of {' '.join(word)}")

    def _span_counts(self, word: Word, start: int, end: int) -> tuple[int, int, int, int]:
        a = c = f = ell = 0
        counts = self._counts
        for s in word[start:end]:
            da, dc, df, dl = counts.get(s) or self._symbol_counts(s)
            a += da
            c += dc
            f += df
            ell += dl
        return a, c, f, ell

    def _feasible(self, counts: tuple[int, int, int, int], p: Production) -> bool:
        da, dc, df, dl = self._delta[p.index]
        n_a, n_c = self._capacity[p.group]
        return feasible(counts[0] + da, counts[1] + dc, counts[2] + df, counts[3] + dl, n_a, n_c)

    def _symbol_counts(self, s: str) -> tuple[int, int, int, int]:
        if s[0] == "[":
            return (1, 0, 0, 0)
        if s[0] == "(" and len(s) > 1:
            return (0, 1, 0, 0)
        if s[0] != "<" or "|" not in s:
            return _ZERO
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
            return (1, 0, 0, 0) if self.single_action_subtrees else (0, 0, 1, 0)
        return _ZERO

    def _rhs_delta(self, p: Production) -> tuple[int, int, int, int]:
        total = [0, 0, 0, 0]
        for s in p.rhs:
            for k, v in enumerate(self._counts.get(s) or self._symbol_counts(s)):
                total[k] += v
        lhs = self._symbol_counts(p.lhs)
        return (total[0] - lhs[0], total[1] - lhs[1], total[2] - lhs[2], total[3] - lhs[3])

    def _min_lengths(self) -> dict[str, int]:
        big = 10**9
        m: dict[str, int] = {nt: big for nt in self._by_lhs}
        changed = True
        while changed:
            changed = False
            for p in self.productions:
                v = sum(m.get(s, 1) if is_nonterminal(s) else 1 for s in p.rhs)
                if v < m[p.lhs]:
                    m[p.lhs] = v
                    changed = True
        bad = [nt for nt, v in m.items() if v >= big]
        if bad:
            raise GrammarError(f"non-terminals that derive no terminal word: {', '.join(bad)}")
        return m

    # --- random derivations --------------------------------------------------------------
    def choose(self, options: Sequence[Production], rng: np.random.Generator,
               policy: RolloutPolicy = DEFAULT_ROLLOUT) -> Production:
        """The rollout policy. When shortcuts compete with ordinary productions, a shortcut
        is taken with probability ``policy.shortcut_weight`` (uniform among shortcuts), so
        that many retained shortcuts do not crowd out fresh subtrees. A fresh level-1 subtree
        starts with conditions (a guarded rule, ``-> ( l1 ... )``) with probability
        ``policy.guarded_weight`` when that is > 0 and the group offers both kinds; a
        subtree that starts with an action always acts, so everything after it in the
        root's list is dead code (and b' drops it). Otherwise production
        p is drawn with weight ``exp(-length_bias * d(p))``, d(p) being how much p lengthens
        the shortest completion of the word: ``length_bias = 0`` is uniform; larger values
        favour small trees (parsimony) by making recursion stop sooner."""
        if len(options) == 1:
            return options[0]
        shortcuts = [p for p in options if p.shortcut]
        if shortcuts and len(shortcuts) < len(options):
            if rng.random() < policy.shortcut_weight:
                return shortcuts[int(rng.integers(len(shortcuts)))]
            options = [p for p in options if not p.shortcut]
            if len(options) == 1:
                return options[0]
        if policy.guarded_weight > 0.0 and options[0].lhs.startswith("<sg|"):
            guarded = [p for p in options if p.rhs[2].startswith("<l1|")]
            if guarded and len(guarded) < len(options):
                if rng.random() < policy.guarded_weight:
                    options = guarded
                else:
                    options = [p for p in options if not p.rhs[2].startswith("<l1|")]
                if len(options) == 1:
                    return options[0]
        if policy.length_bias == 0.0:
            return options[int(rng.integers(len(options)))]
        delta = self._len_delta
        low = min(delta[p.index] for p in options)
        weights = [math.exp(-policy.length_bias * (delta[p.index] - low)) for p in options]
        x = rng.random() * sum(weights)
        for p, w in zip(options, weights, strict=True):
            x -= w
            if x < 0:
                return p
        return options[-1]

    def complete(self, word: Word, rng: np.random.Generator,
                 policy: RolloutPolicy = DEFAULT_ROLLOUT, incumbent: Sequence[str] = ()) -> Word:
        """Derive a terminal word from ``word``: repeatedly expand the left-most non-terminal
        with a production drawn by :meth:`choose` (the rollout); ``incumbent`` (shortcut
        symbols) may complete the root's list, see :class:`~bt_search.rollout.Completer`.
        Without an incumbent this is the fast path of :meth:`complete_slow`, which it
        matches draw for draw."""
        return Completer(self, rng, policy, incumbent).run(word)

    def complete_slow(self, word: Word, rng: np.random.Generator,
                      policy: RolloutPolicy = DEFAULT_ROLLOUT) -> Word:
        """Reference implementation of :meth:`complete` on whole words."""
        while True:
            i = next((k for k, s in enumerate(word) if s[0] == "<"), -1)
            if i < 0:
                return word
            options = self.productions_at(word, i)
            if not options:
                raise GrammarError(f"dead end at {word[i]} in {' '.join(word)}")
            word = self.apply(word, i, self.choose(options, rng, policy))

    def random_word(self, rng: np.random.Generator,
                    policy: RolloutPolicy = DEFAULT_ROLLOUT) -> Word:
        return self.complete(self.start, rng, policy)

    def random_tree(self, rng: np.random.Generator,
                    policy: RolloutPolicy = DEFAULT_ROLLOUT) -> Tree:
        return self.to_tree(self.random_word(rng, policy))

    # --- parsing trees back into derivations ---------------------------------------------
    def derivation(self, tree: Tree) -> list[Application] | None:
        """A left-most derivation of ``tree`` from the start symbol that respects every
        context rule (found by a memoized top-down parse, then replayed forward), or None if
        the grammar cannot derive it."""
        target = word_tokens(str(tree))
        memo: dict[tuple[tuple[str, ...], int, int], list[Production] | None] = {}

        def seq(symbols: tuple[str, ...], i: int, j: int) -> list[Production] | None:
            """A derivation (pre-order production list) of target[i:j] from ``symbols``."""
            key = (symbols, i, j)
            if key in memo:
                return memo[key]
            memo[key] = None  # guards left recursion
            result: list[Production] | None = None
            if not symbols:
                result = [] if i == j else None
            elif j - i >= len(symbols):
                head, rest = symbols[0], symbols[1:]
                if not is_nonterminal(head):
                    if target[i] == head:
                        result = seq(rest, i + 1, j)
                else:
                    for k in range(i + 1, j - len(rest) + 1):
                        tail = seq(rest, k, j)
                        if tail is None:
                            continue
                        for p in self._by_lhs.get(head, ()):
                            sub = seq(p.rhs, i, k)
                            if sub is not None:
                                result = [p, *sub, *tail]
                                break
                        if result is not None:
                            break
            memo[key] = result
            return result

        found = seq(self.start, 0, len(target))
        if found is None:
            return None
        word = self.start
        steps: list[Application] = []
        for p in found:  # replay as a left-most derivation, checking every context rule
            i = next(k for k, s in enumerate(word) if s[0] == "<")
            if p not in self.productions_at(word, i):
                return None
            steps.append((i, p))
            word = self.apply(word, i, p)
        return steps if word == target else None

    def __repr__(self) -> str:
        return (f"Grammar({self.variant}, {len(self.groups)} groups, default="
                f"{self.default_action!r}, {len(self.productions)} productions, "
                f"{len(self.shortcuts)} shortcuts)")


def word_tokens(text: str) -> Word:
    """The terminal word of a canonical tree text."""
    return tuple(text.split(" "))


def _check_groups(groups: tuple[Group, ...], default_action: str | None) -> None:
    if not groups:
        raise GrammarError("at least one group of actions and conditions is needed")
    for g in groups:
        if not g.actions:
            raise GrammarError(f"group {g.name!r} has no action: every subtree needs one")
    if default_action is not None and default_action not in {a for g in groups for a in g.actions}:
        raise GrammarError(f"default action {default_action!r} is in no group")


def make_grammar(variant: str, groups: Sequence[Group], default_action: str | None, *,
                 max_length: int = 160, single_action_subtrees: bool = True) -> Grammar:
    """The grammar for one of the paper's comparison variants:

    - ``structured``: Table I over the groups, with the default subtree if there is one;
    - ``no_groups``: Table I with a single group holding every action and condition;
    - ``no_default``: Table I without the default subtree;
    - ``no_structure``: the simplified grammar of Sec. V-A (no groups, no default).
    """
    groups = tuple(groups)
    if variant not in VARIANTS:
        raise GrammarError(f"unknown grammar variant {variant!r}: expected one of "
                           f"{', '.join(VARIANTS)}")
    all_actions = tuple(dict.fromkeys(a for g in groups for a in g.actions))
    all_conditions = tuple(dict.fromkeys(c for g in groups for c in g.conditions))
    if variant == "no_structure":
        return Grammar.no_structure(all_actions, all_conditions, max_length=max_length)
    if variant == "no_groups":
        groups = (Group("all", all_actions, all_conditions),)
    if variant == "no_default":
        default_action = None
    return Grammar.structured(groups, default_action, max_length=max_length,
                              single_action_subtrees=single_action_subtrees, variant=variant)


def enumerate_words(grammar: Grammar, limit: int) -> list[Word]:
    """Up to ``limit`` terminal words in breadth-first order (for small tests)."""
    frontier: list[Word] = [grammar.start]
    seen = set(frontier)
    out: list[Word] = []
    while frontier and len(out) < limit:
        nxt = []
        for w in frontier:
            for i, p in grammar.applications(w):
                v = grammar.apply(w, i, p)
                if v in seen:
                    continue
                seen.add(v)
                if grammar.is_terminal(v):
                    out.append(v)
                else:
                    nxt.append(v)
        frontier = nxt
    return list(itertools.islice(out, limit))
