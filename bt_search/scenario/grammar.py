"""A scenario's declared grammar (its ``grammar`` section), built and checked at load.

The section is read key by key in :mod:`bt_search.scenario.top_level`; here the grammar is
built over the scenario's groups once, and a few random derivations are parsed as trees, so
that a grammar that cannot be built, or derives words that are not trees, is refused when
the file is loaded rather than in the middle of a search.
"""

from __future__ import annotations

import numpy as np

from bt_search.errors import GrammarError, ScenarioError, TreeSyntaxError
from bt_search.grammar.core import make_grammar
from bt_search.grammar.declared import GrammarSpec
from bt_search.grammar.groups import Group
from bt_search.grammar.rollout import complete
from bt_search.grammar.words import word_text
from bt_search.tree.model import parse

CHECKED_ROLLOUTS = 20
"""Random trees a declared grammar derives at load, each checked to be a tree."""


def check_declared(spec: GrammarSpec, groups: tuple[Group, ...], default: str | None) -> None:
    """Build the declared grammar once, and derive a few random trees from it, so that a
    grammar that cannot be built, or derives words that are not trees, is refused at load
    (a :class:`ScenarioError` naming ``grammar``)."""
    try:
        grammar = make_grammar("structured", groups, default, declared=spec)
        rng = np.random.default_rng(0)
        for _ in range(CHECKED_ROLLOUTS):
            word = complete(grammar, grammar.start, rng)
            try:
                parse(word_text(word))
            except TreeSyntaxError as e:
                raise GrammarError(f"grammar.productions: derives {word_text(word)!r}, which "
                                   f"is not a tree: {e}") from None
    except GrammarError as e:
        msg = str(e)
        raise ScenarioError(msg if msg.startswith("grammar") else
                            f"grammar.productions: {msg}") from None
