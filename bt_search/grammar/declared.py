"""Grammars a scenario declares: productions written as data, on top of Table I or alone.

A scenario's ``grammar`` section (read by :mod:`bt_search.scenario.loader`) is a
:class:`GrammarSpec`. Its productions are BNF-like lines, one non-terminal each::

    <s>     ::= (task_done) | -> ( <seq:fetch0> <seq:deliver> )
    <guard> ::= <Cv:fetch0> | (have_block)

Symbols are separated by spaces: the tree's own tokens (``?``, ``->``, ``!``, ``(``, ``)``,
``[action]``, ``(condition)``) and non-terminals ``<name>``; ``|`` separates alternatives and
``#`` starts a comment. With ``extends: table-i`` (the default) the lines add alternatives to
the paper's Table I over the scenario's groups, whose top symbols ``<S>``, ``<s>`` (one
level-1 subtree), ``<s+>`` and ``<A*>`` a line may use or extend; with ``extends: none``
the lines are the whole grammar and must define ``<S>``. Built-in non-terminals over a group
``G`` (they need no line):

- ``<A:G>``, ``<C:G>``: one action, one condition of ``G``; ``<Cv:G>``: a condition of ``G``
  or its negation ``! ( (c) )``;
- ``<seq:G>`` (``G`` listed in ``ordered``: its actions are in the order in which they can
  follow one another): a non-empty sequence of *steps* whose actions are an
  order-preserving subsequence of ``G``'s, each step an action or a guarded block
  ``? ( <Cv:G> -> ( steps ) )``, blocks nested at most ``depth`` deep.

``<seq:G>`` is context-free: it expands into indexed non-terminals
``<seq:G:k:m:d:s:e>`` (the steps use actions ``k .. m-1`` of ``G`` at nesting depth ``d``;
``s``/``e``: the first/last action is exactly ``k``/``m-1``) and ``<blk:G:k:j:d>`` (a block
over actions ``k .. j-1``, both ends exact), generated only where reachable. Every tree it
derives has exactly one derivation. Declared non-terminals carry no ``|`` in their name, so
Table I's context rules (distinct leaves per subtree, finishable resources) never apply to
them: a declared grammar is a plain context-free grammar, and every non-terminal must derive
a terminal word (checked when the grammar is built).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from bt_search.errors import GrammarError
from bt_search.grammar.groups import Group
from bt_search.grammar.tables import Rule
from bt_search.grammar.words import Word
from bt_search.tree.model import NAME_PATTERN

EXTENDS = ("table-i", "none")
"""What a declared grammar builds on: the paper's Table I over the groups, or nothing."""

BUILTINS = ("A", "C", "Cv", "seq")
"""The built-in non-terminals over a group: ``<A:G>``, ``<C:G>``, ``<Cv:G>``, ``<seq:G>``."""

_NT_RE = re.compile(r"<[A-Za-z_][A-Za-z0-9_+*\-]*>")
_BUILTIN_RE = re.compile(rf"<({'|'.join(BUILTINS)}):({NAME_PATTERN})>")
_ACTION_RE = re.compile(rf"\[{NAME_PATTERN}\]")
_CONDITION_RE = re.compile(rf"\({NAME_PATTERN}\)")
_STRUCTURE = ("?", "->", "!", "(", ")")


@dataclass(frozen=True)
class Line:
    """One production line: a non-terminal and its alternatives (each a word)."""

    lhs: str
    alternatives: tuple[Word, ...]

    def __str__(self) -> str:
        return f"{self.lhs} ::= " + " | ".join(" ".join(a) for a in self.alternatives)


@dataclass(frozen=True)
class GrammarSpec:
    """A grammar a scenario declares (see the module docstring)."""

    lines: tuple[Line, ...]
    extends: str = "table-i"
    ordered: tuple[str, ...] = ()
    """Groups whose actions are listed in the order they can follow one another."""
    depth: int = 1
    """How deep ``<seq:G>``'s guarded blocks may nest."""

    def text(self) -> str:
        """The productions, one line each, as a user would write them."""
        return "\n".join(str(line) for line in self.lines)

    def summary(self, productions: int) -> str:
        """What ``bt-search validate`` shows: the settings, then the lines, indented."""
        ordered = ", ".join(self.ordered) or "none"
        head = (f"  grammar: extends {self.extends}, ordered {ordered}, depth {self.depth}, "
                f"{productions} productions in all (built-ins and base included)")
        return "\n".join([head, *(f"    {line}" for line in self.lines)])


def parse_lines(text: str, where: str = "grammar.productions") -> tuple[Line, ...]:
    """The production lines of ``text``; a :class:`GrammarError` naming the line for a
    malformed one. Lines for the same non-terminal are merged, in order."""
    merged: dict[str, list[Word]] = {}
    for n, line in enumerate(text.splitlines(), 1):
        at = f"{where} line {n}"
        body = line.split("#", 1)[0].strip()
        if not body:
            continue
        lhs, sep, rhs = body.partition("::=")
        lhs = lhs.strip()
        if not sep:
            raise GrammarError(f"{at}: expected '<name> ::= symbols | symbols', got {body!r}")
        if not _NT_RE.fullmatch(lhs) or _BUILTIN_RE.fullmatch(lhs):
            raise GrammarError(f"{at}: the left side must be one non-terminal <name> (letters, "
                               f"digits, _ + * -; not a built-in <A:G>...), got {lhs!r}")
        alternatives: list[list[str]] = [[]]
        for s in rhs.split():
            if s == "|":
                alternatives.append([])
            else:
                alternatives[-1].append(s)
        for alt in alternatives:
            if not alt:
                raise GrammarError(f"{at}: an empty alternative in {body!r}: every "
                                   "alternative needs a symbol")
            symbols = tuple(alt)
            _check_alternative(symbols, at)
            merged.setdefault(lhs, []).append(symbols)
    if not merged:
        raise GrammarError(f"{where}: no production: write lines '<name> ::= symbols'")
    return tuple(Line(lhs, tuple(dict.fromkeys(alts))) for lhs, alts in merged.items())


def _check_alternative(symbols: Word, at: str) -> None:
    """Each symbol is a tree token or a non-terminal, brackets balance, an operator opens a
    bracket and no bracket pair is empty."""
    depth = 0
    for k, s in enumerate(symbols):
        if s[0] == "<" and "|" in s:
            raise GrammarError(f"{at}: {s} is one of Table I's own symbols; use "
                               "<A:group>, <C:group>, <Cv:group> or <seq:group>")
        if not (s in _STRUCTURE or _ACTION_RE.fullmatch(s) or _CONDITION_RE.fullmatch(s)
                or _NT_RE.fullmatch(s) or _BUILTIN_RE.fullmatch(s)):
            raise GrammarError(f"{at}: unknown symbol {s!r}: expected ?, ->, !, (, ), "
                               "[action], (condition), <name> or <A|C|Cv|seq:group>")
        nxt = symbols[k + 1] if k + 1 < len(symbols) else ""
        if s in ("?", "->", "!") and nxt != "(":
            raise GrammarError(f"{at}: {s!r} must be followed by '('")
        if s == "(":
            if k == 0 or symbols[k - 1] not in ("?", "->", "!"):
                raise GrammarError(f"{at}: '(' opens the children of ?, -> or ! only")
            if nxt == ")":
                raise GrammarError(f"{at}: '{symbols[k - 1]} ( )' has no child")
            depth += 1
        elif s == ")":
            depth -= 1
            if depth < 0:
                raise GrammarError(f"{at}: ')' closes no '('")
    if depth:
        raise GrammarError(f"{at}: {depth} '(' not closed")


def declared_rules(spec: GrammarSpec, groups: Sequence[Group],
                   base: Iterable[Rule] = ()) -> list[Rule]:
    """The rules of ``spec`` after ``base`` (Table I's, or none): the lines' alternatives,
    then the built-in non-terminals they reach, expanded. ``groups`` are the scenario's
    (the built-ins name them); a :class:`GrammarError` for an unknown group, leaf or
    non-terminal."""
    by_name = {g.name: g for g in groups}
    actions = {a for g in groups for a in g.actions}
    conditions = {c for g in groups for c in g.conditions}
    for name in spec.ordered:
        if name not in by_name:
            raise GrammarError(f"grammar.ordered: no group named {name!r}; the groups: "
                               f"{', '.join(by_name)}")
    rules = list(base)
    defined = {r[0] for r in rules} | {line.lhs for line in spec.lines}
    if spec.extends == "none" and "<S>" not in defined:
        raise GrammarError("grammar.productions: with 'extends: none' the grammar must "
                           "define the start symbol <S>")
    if (spec.extends == "table-i" and any(line.lhs == "<A*>" for line in spec.lines)
            and not any(r[0] == "<A*>" for r in rules)):
        raise GrammarError("grammar.productions: <A*> is the default subtree; the scenario "
                           "has no default_action")
    expander = _Expander(by_name, set(spec.ordered), spec.depth)
    pending: list[str] = []
    for line in spec.lines:
        for alt in line.alternatives:
            for s in alt:
                _check_symbol(s, line, by_name, actions, conditions, defined)
                if _BUILTIN_RE.fullmatch(s):
                    pending.append(s)
            rules.append((line.lhs, alt, -1, None, False))
    rules += expander.expand(pending)
    return rules


def _check_symbol(s: str, line: Line, groups: Mapping[str, Group], actions: set[str],
                  conditions: set[str], defined: set[str]) -> None:
    at = f"grammar.productions: {line.lhs}"
    if _ACTION_RE.fullmatch(s) and s[1:-1] not in actions:
        raise GrammarError(f"{at}: unknown action {s}: the groups offer "
                           f"{', '.join(sorted(actions))}")
    if _CONDITION_RE.fullmatch(s) and s[1:-1] not in conditions:
        raise GrammarError(f"{at}: unknown condition {s}: the groups offer "
                           f"{', '.join(sorted(conditions)) or 'none'}")
    m = _BUILTIN_RE.fullmatch(s)
    if m is not None:
        if m.group(2) not in groups:
            raise GrammarError(f"{at}: {s} names no group; the groups: {', '.join(groups)}")
        return
    if _NT_RE.fullmatch(s) and s not in defined:
        raise GrammarError(f"{at}: {s} is never defined (no line '{s} ::= ...')")


class _Expander:
    """The rules of the built-in non-terminals, made where reachable."""

    def __init__(self, groups: Mapping[str, Group], ordered: set[str], depth: int):
        self.groups, self.ordered, self.depth = groups, ordered, depth

    def expand(self, symbols: Iterable[str]) -> list[Rule]:
        out: list[Rule] = []
        todo = list(dict.fromkeys(symbols))
        done = set(todo)
        while todo:
            sym = todo.pop()
            for rhs in self._alternatives(sym):
                out.append((sym, rhs, -1, None, False))
                for s in rhs:
                    if s[0] == "<" and s not in done:
                        done.add(s)
                        todo.append(s)
        out.sort(key=lambda r: _order_key(r[0]))  # a fixed order, whatever the traversal
        return out

    def _alternatives(self, sym: str) -> list[Word]:
        kind, name, *idx = sym[1:-1].split(":")
        g = self.groups[name]
        if kind == "A":
            return [(f"[{a}]",) for a in g.actions]
        if kind == "C":
            if not g.conditions:
                raise GrammarError(f"grammar.productions: <C:{name}>: group {name!r} has no "
                                   "condition")
            return [(f"({c})",) for c in g.conditions]
        if kind == "Cv":
            return [(f"<C:{name}>",), ("!", "(", f"<C:{name}>", ")")]
        if kind == "seq" and not idx:
            if name not in self.ordered:
                raise GrammarError(f"grammar.productions: <seq:{name}> needs group {name!r} "
                                   "listed in grammar.ordered (its actions in the order they "
                                   "can follow one another)")
            return [(_seq(name, 0, len(g.actions), 0, 0, 0),)]
        if kind == "seq":
            k, m, d, s, e = (int(x) for x in idx)
            return self._steps(name, k, m, d, s, e)
        k, j, d = (int(x) for x in idx)  # a block
        if not g.conditions:
            raise GrammarError(f"grammar.productions: <seq:{name}> guards its blocks with "
                               f"group {name!r}'s conditions, and it has none: set depth 0")
        return [("?", "(", f"<Cv:{name}>", "->", "(", _seq(name, k, j, d + 1, 1, 1), ")", ")")]

    def _steps(self, name: str, k: int, m: int, d: int, s: int, e: int) -> list[Word]:
        """The alternatives of ``<seq:name:k:m:d:s:e>`` (the module docstring)."""
        a_k = f"[{self.groups[name].actions[k]}]"
        out: list[Word] = []
        if not s and k + 1 < m:
            out.append((_seq(name, k + 1, m, d, 0, e),))
        if not e or k == m - 1:
            out.append((a_k,))
        if k + 1 < m:
            out.append((a_k, _seq(name, k + 1, m, d, 0, e)))
        if d < self.depth:
            for j in range(k + 1, m + 1):
                block = f"<blk:{name}:{k}:{j}:{d}>"
                if not e or j == m:
                    out.append((block,))
                if j < m:
                    out.append((block, _seq(name, j, m, d, 0, e)))
        return out


def _seq(name: str, k: int, m: int, d: int, s: int, e: int) -> str:
    return f"<seq:{name}:{k}:{m}:{d}:{s}:{e}>"


def _order_key(sym: str) -> tuple[object, ...]:
    kind, name, *idx = sym[1:-1].split(":")
    return (name, BUILTINS.index(kind) if kind in BUILTINS else len(BUILTINS), kind,
            tuple(int(x) for x in idx))
