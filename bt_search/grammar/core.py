"""The behavior-tree grammar of the paper's Table I, its variants, and derivations over it.

Words are tuples of symbols (see :mod:`bt_search.grammar.words`). Non-terminals are written
``<name>`` or ``<name|g>`` for group index ``g``: ``<S>`` (start), ``<s>``, ``<s+>``,
``<A*>``, ``<sg|g>``, ``<f|g>``, ``<A|g>``, ``<C|g>``, ``<Cv|g>`` (the paper's C-check: a
condition or its negation), ``<r1|g>``, ``<l1|g>``, ``<r2|g>``, ``<l2|g>``; the simplified
grammar of Sec. V-A uses ``<S>``, ``<l>``, ``<r>``.

The structured grammar enforces the paper's constraints: conditions left of sibling actions
(by the r/l productions), one group per level-1 subtree (each ``<sg|g>`` derives only group
``g`` symbols), an action or condition at most once per level-1 subtree, and the right-most
subtree ``-> ( [a*] )`` when a default action exists. The last two are context conditions:
:meth:`Grammar.productions_at` filters productions that would repeat a leaf in its subtree,
or leave the subtree without enough distinct actions and conditions to finish (so every
derivation can always be completed), or push the word past ``max_length`` symbols (so
recursive rules terminate; when every option is too long the shortest are kept).

One addition to Table I, ``sg -> -> ( A )`` (``single_action_subtrees``, on by default;
why: docs/design.md).

Random derivations (rollouts) build on this module: :mod:`bt_search.grammar.rollout`.
"""

from __future__ import annotations

from collections.abc import Container, Iterable, Iterator, Sequence

from bt_search.errors import GrammarError
from bt_search.grammar.declared import GrammarSpec, declared_rules
from bt_search.grammar.groups import Group
from bt_search.grammar.parsing import Parser
from bt_search.grammar.resources import ZERO, Counts, add, feasible, symbol_counts
from bt_search.grammar.tables import Rule, simplified_rules, table_i_rules
from bt_search.grammar.words import (
    START,
    Application,
    Production,
    Word,
    in_subtree_context,
    is_nonterminal,
    shortcut_symbol,
    subtree_span,
    word_text,
    word_tokens,
)
from bt_search.tree.model import Kind, Tree, fallback, parse

VARIANTS = ("structured", "no_groups", "no_default", "no_structure")


class Grammar:
    """A formal grammar F = [T, N, P, S] over behavior trees. Immutable once built.

    Build one with :meth:`structured`, :meth:`no_structure` or :func:`make_grammar`; add
    shortcut productions with :meth:`with_shortcuts`.
    """

    def __init__(
        self,
        productions: Iterable[Rule],
        groups: tuple[Group, ...],
        default_action: str | None,
        variant: str,
        max_length: int,
        single_action_subtrees: bool,
        shortcuts: tuple[Tree, ...] = (),
        declared: GrammarSpec | None = None,
    ):
        self.groups = groups
        self.default_action = default_action
        self.variant = variant
        self.max_length = max_length
        self.single_action_subtrees = single_action_subtrees
        self.shortcuts = shortcuts
        self.declared = declared
        """The scenario's declared grammar these productions include, if any."""
        self.structured_rules = variant != "no_structure" and (
            declared is None or declared.extends == "table-i")
        """Table I's structure: a fallback root over at least two level-1 subtrees, and its
        context rules inside them."""
        self.productions: tuple[Production, ...] = tuple(
            Production(i, lhs, rhs, g, leaf, sc)
            for i, (lhs, rhs, g, leaf, sc) in enumerate(productions)
        )
        by_lhs: dict[str, list[Production]] = {}
        by_first: dict[str, list[Production]] = {}
        for p in self.productions:
            by_lhs.setdefault(p.lhs, []).append(p)
            by_first.setdefault(p.rhs[0], []).append(p)
        self._by_lhs = {k: tuple(v) for k, v in by_lhs.items()}
        self._by_first = {k: tuple(v) for k, v in by_first.items()}
        self.nonterminals = frozenset(by_lhs)
        self.shortcut_lhs = "<s>" if self.structured_rules or "<s>" in by_lhs else "<S>"
        """Where learned subtrees enter (``s -> z``): a level-1 subtree ``<s>`` (Table I, or a
        declared grammar that has one), else the start symbol."""
        self.terminals = frozenset(
            s for p in self.productions for s in p.rhs if not is_nonterminal(s))
        self._minlen = self._min_lengths()
        self._counts = {s: symbol_counts(s, single_action_subtrees) for p in self.productions
                        for s in (p.lhs, *p.rhs)}
        self._resource_deltas = tuple(self._rhs_delta(p) for p in self.productions)
        self._length_deltas = tuple(sum(self._minlen.get(s, 1) for s in p.rhs)
                                    - self._minlen[p.lhs] for p in self.productions)
        self._capacity = tuple((len(g.actions), len(g.conditions)) for g in groups)
        self._parser: Parser | None = None  # built on the first derivation

    # --- construction --------------------------------------------------------------------
    @classmethod
    def structured(cls, groups: Sequence[Group], default_action: str | None = None, *,
                   max_length: int = 160, single_action_subtrees: bool = True,
                   variant: str = "structured") -> Grammar:
        """The grammar of Table I over ``groups`` (with a default subtree if given)."""
        groups = tuple(groups)
        rules = table_i_rules(groups, default_action, single_action_subtrees)
        return cls(rules, groups, default_action, variant, max_length, single_action_subtrees)

    @classmethod
    def from_spec(cls, spec: GrammarSpec, groups: Sequence[Group], default_action: str | None,
                  scenario_groups: Sequence[Group] | None = None, *, max_length: int = 160,
                  single_action_subtrees: bool = True, variant: str = "structured") -> Grammar:
        """A declared grammar: ``spec``'s productions over Table I's over ``groups`` (with
        the default subtree if given), or alone (``extends: none``); its built-ins name
        ``scenario_groups`` (default: ``groups``)."""
        groups = tuple(groups)
        base = (table_i_rules(groups, default_action, single_action_subtrees)
                if spec.extends == "table-i" else [])
        rules = declared_rules(spec, tuple(scenario_groups or groups), base)
        if spec.extends == "none":
            default_action = None
        return cls(rules, groups, default_action, variant, max_length, single_action_subtrees,
                   declared=spec)

    @classmethod
    def no_structure(cls, actions: Sequence[str], conditions: Sequence[str], *,
                     max_length: int = 160) -> Grammar:
        """The simplified grammar of Sec. V-A (no structure, no groups, no default)."""
        group = Group("all", tuple(actions), tuple(conditions))
        rules = simplified_rules(actions, conditions)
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
        base: list[Rule] = [(p.lhs, p.rhs, p.group, p.leaf, p.shortcut)
                            for p in self.productions if not p.shortcut]
        base += [(self.shortcut_lhs, (shortcut_symbol(t),), -1, None, True) for t in merged]
        return Grammar(base, self.groups, self.default_action, self.variant, self.max_length,
                       self.single_action_subtrees, tuple(merged), self.declared)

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

    # --- read-only tables (what rollouts need) -------------------------------------------
    def productions_for(self, symbol: str) -> tuple[Production, ...]:
        """Every production with left-hand side ``symbol``, in grammar order, before any
        context rule (empty for a terminal or an unknown symbol)."""
        return self._by_lhs.get(symbol, ())

    @property
    def length_deltas(self) -> tuple[int, ...]:
        """By production index: how much the production lengthens the shortest terminal
        completion of a word it is applied to (0 or more; ignores context)."""
        return self._length_deltas

    @property
    def resource_deltas(self) -> tuple[Counts, ...]:
        """By production index: how the production changes the needs (see
        :mod:`bt_search.grammar.resources`) of the level-1 subtree it is applied in."""
        return self._resource_deltas

    def symbol_counts(self, symbol: str) -> Counts:
        """The needs of one symbol inside a level-1 subtree (``ZERO`` outside them)."""
        return self._counts.get(symbol) or symbol_counts(symbol, self.single_action_subtrees)

    def span_counts(self, word: Word, start: int, end: int) -> Counts:
        """The summed needs of ``word[start:end]`` (a level-1 subtree)."""
        total = ZERO
        for s in word[start:end]:
            total = add(total, self.symbol_counts(s))
        return total

    def fits(self, p: Production, counts: Counts, used: Container[str]) -> bool:
        """The context rule of the structured grammar: may ``p`` be applied in a level-1
        subtree with needs ``counts`` that holds the leaves ``used``? Not if it repeats a leaf
        or leaves the subtree more than its group's distinct leaves can finish."""
        if p.leaf is not None and p.leaf in used:
            return False
        da, dc, df, dl = self._resource_deltas[p.index]
        n_a, n_c = self._capacity[p.group]
        return feasible(counts[0] + da, counts[1] + dc, counts[2] + df, counts[3] + dl, n_a, n_c)

    def within_length(self, options: list[Production], base: int) -> list[Production]:
        """The length rule: the ``options`` that keep a word whose shortest completion has
        ``base`` symbols within ``max_length``; if none does, the ones that lengthen it
        least (empty only for empty ``options``)."""
        if not options:
            return options
        limit = self.max_length
        delta = self._length_deltas
        short = [p for p in options if base + delta[p.index] <= limit]
        if short:
            return short
        best = min(delta[p.index] for p in options)
        return [p for p in options if delta[p.index] == best]

    # --- productions in context ----------------------------------------------------------
    def productions_at(self, word: Word, i: int) -> list[Production]:
        """The productions applicable at position ``i`` of ``word`` (a non-terminal)."""
        options = self._by_lhs.get(word[i], ())
        if self.structured_rules and in_subtree_context(word[i]):
            start, end = subtree_span(word, i)
            counts = self.span_counts(word, start, end)
            span = word[start:end]
            ok = [p for p in options if self.fits(p, counts, span)]
        else:
            ok = list(options)
        return self.within_length(ok, self.min_length(word))

    def allows(self, word: Word, i: int, production: Production) -> bool:
        """Is ``production`` applicable at position ``i`` of ``word``, context included?"""
        return production in self.productions_at(word, i)

    def applications(self, word: Word) -> list[Application]:
        """Every (position, production) applicable anywhere in ``word``, left to right."""
        return [(i, p) for i, s in enumerate(word) if s[0] == "<"
                for p in self.productions_at(word, i)]

    @staticmethod
    def apply(word: Word, i: int, production: Production) -> Word:
        if word[i] != production.lhs:
            raise ValueError(f"symbol {word[i]!r} at {i} is not {production.lhs!r}")
        return word[:i] + production.rhs + word[i + 1:]

    def inverse_applications(self, word: Word) -> Iterator[tuple[Word, int, Production]]:
        """Inverse production application: every ``(prev, j, p)`` with ``apply(prev, j, p)
        == word`` (``p``'s right-hand side stands at ``j``), by position then production,
        before any context rule (check those with :meth:`allows`)."""
        for j, sym in enumerate(word):
            for p in self._by_first.get(sym, ()):
                n = len(p.rhs)
                if word[j:j + n] == p.rhs:
                    yield (*word[:j], p.lhs, *word[j + n:]), j, p

    def backward(self, word: Word) -> list[tuple[Word, int, Production]]:
        """Every word that derives ``word`` in one applicable forward step, with that step."""
        return [(prev, j, p) for prev, j, p in self.inverse_applications(word)
                if self.allows(prev, j, p)]

    def keeps_bare(self, z: Tree) -> bool:
        """Is ``z``, a level-1 subtree without an action, one to keep as a shortcut: a bare
        condition (or its negation) that this declared grammar derives at level 1, such as a
        fallback's ``(task_done)``? Table I derives none."""
        if self.declared is None or z.kind not in (Kind.CONDITION, Kind.NOT):
            return False
        return self.derivation(fallback(z, z)) is not None

    # --- parsing trees back into derivations ---------------------------------------------
    def derivation(self, tree: Tree) -> list[Application] | None:
        """A left-most derivation of ``tree`` from the start symbol that respects every
        context rule (found by a memoized top-down parse,
        :class:`~bt_search.grammar.parsing.Parser`, then replayed forward), or None if the
        grammar cannot derive it."""
        if self._parser is None:
            self._parser = Parser(self.start[0], self._by_lhs, self._minlen)
        target = word_tokens(str(tree))
        found = self._parser.parse(target)
        if found is None:
            return None
        word = self.start
        steps: list[Application] = []
        for p in found:  # replay as a left-most derivation, checking every context rule
            i = next(k for k, s in enumerate(word) if s[0] == "<")
            if not self.allows(word, i, p):
                return None
            steps.append((i, p))
            word = self.apply(word, i, p)
        return steps if word == target else None

    # --- internals -----------------------------------------------------------------------
    def _rhs_delta(self, p: Production) -> Counts:
        total = ZERO
        for s in p.rhs:
            total = add(total, self.symbol_counts(s))
        lhs = symbol_counts(p.lhs, self.single_action_subtrees)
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

    def __repr__(self) -> str:
        return (f"Grammar({self.variant}, {len(self.groups)} groups, default="
                f"{self.default_action!r}, {len(self.productions)} productions, "
                f"{len(self.shortcuts)} shortcuts)")


def make_grammar(variant: str, groups: Sequence[Group], default_action: str | None, *,
                 max_length: int = 160, single_action_subtrees: bool = True,
                 declared: GrammarSpec | None = None) -> Grammar:
    """The grammar for one of the paper's comparison variants:

    - ``structured``: Table I over the groups, with the default subtree if there is one;
    - ``no_groups``: Table I with a single group holding every action and condition;
    - ``no_default``: Table I without the default subtree;
    - ``no_structure``: the simplified grammar of Sec. V-A (no groups, no default).

    With ``declared`` (the scenario's own productions, :mod:`bt_search.grammar.declared`)
    the first three add them to their Table I (or, for ``extends: none``, use them alone);
    the built-ins ``<A:G>``, ``<seq:G>``, ... name the scenario's ``groups`` in every
    variant. ``no_structure`` is the simplified grammar whatever the scenario declares: it
    is the comparison method without structure.
    """
    groups = tuple(groups)
    if variant not in VARIANTS:
        raise GrammarError(f"unknown grammar variant {variant!r}: expected one of "
                           f"{', '.join(VARIANTS)}")
    all_actions = tuple(dict.fromkeys(a for g in groups for a in g.actions))
    all_conditions = tuple(dict.fromkeys(c for g in groups for c in g.conditions))
    if variant == "no_structure":
        return Grammar.no_structure(all_actions, all_conditions, max_length=max_length)
    scenario_groups = groups
    if variant == "no_groups":
        groups = (Group("all", all_actions, all_conditions),)
    if variant == "no_default":
        default_action = None
    if declared is not None:
        return Grammar.from_spec(declared, groups, default_action, scenario_groups,
                                 max_length=max_length,
                                 single_action_subtrees=single_action_subtrees, variant=variant)
    return Grammar.structured(groups, default_action, max_length=max_length,
                              single_action_subtrees=single_action_subtrees, variant=variant)
