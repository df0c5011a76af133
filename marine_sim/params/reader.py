"""Reading one mapping of ``task_params``: typed values with defaults, errors naming the key.

Every section parser of :mod:`marine_sim.params` reads through a :class:`Section` (the
reader of :mod:`bt_search.sections`, re-exported here)::

    s = Section(task_params.get("vehicle"), "task_params.vehicle", ("mass", "max_speed"))
    s.positive("mass", 150.0)      # ScenarioError "task_params.vehicle.mass: ..." if bad

Run in describe mode, the same parsers give the JSON Schema of ``task_params``
(:func:`marine_sim.params.marine.params_schema`), its descriptions taken by
:func:`key_docs` from the key listing in :mod:`marine_sim.params`' docstring.
"""

from __future__ import annotations

import re

from bt_search.sections import Section, distribution

__all__ = ["ROOT", "Section", "distribution", "key_docs"]

ROOT = "task_params"
"""The key path of the whole mapping, at the start of every error message."""

_KEY_LINE = re.compile(r"^( {4,})([a-z_0-9]+):(.*)$")
_MORE_LINE = re.compile(r"^ +#(.*)$")
_INLINE_KEY = re.compile(r"([a-z_0-9]+):")


def key_docs(listing: str, root: str = ROOT) -> dict[str, str]:
    """Key path -> the comment documenting it, from a listing of keys like::

        current:
          speed:   0.3        # uniform drift (m/s)
                              #   continued on the next line

    (four spaces in at the top, two more per level). Keys of an inline mapping
    (``area: {width: 600}``) are listed with an empty comment."""
    docs: dict[str, str] = {}
    stack: list[str] = []
    last = ""
    for line in listing.splitlines():
        more = _MORE_LINE.match(line)
        if more and last:
            docs[last] = f"{docs[last]} {more.group(1).strip()}".strip()
            continue
        found = _KEY_LINE.match(line)
        if not found:
            last = ""
            continue
        depth = (len(found.group(1)) - 4) // 2
        del stack[depth:]
        stack.append(found.group(2))
        value, _, comment = found.group(3).partition("#")
        last = ".".join([root, *stack])
        docs[last] = " ".join(comment.split())
        if value.strip().startswith("{"):
            for inner in _INLINE_KEY.findall(value):
                docs.setdefault(f"{last}.{inner}", "")
    return docs
