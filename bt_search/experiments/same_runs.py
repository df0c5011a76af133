"""Is a results folder's recorded scenario the one being run now? One rule for
``experiment`` and ``bench --search`` folders, which resume from what they hold.

Two scenarios describe the same runs when they agree after both are made complete (every
``learning`` and ``evaluation`` key, defaults filled in: a folder written before a learning
key existed, whose default keeps the old behaviour, is the same runs to the code that has
it) and the learning keys the command sets on each trial itself (``method`` and
``max_evaluations``: the command's ``--methods`` and budget, recorded beside the scenario)
are left out, so that a scenario file whose own budget changed still resumes its folders.
A real difference is named by its dotted key path.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Mapping
from typing import Any

from bt_search.errors import BtSearchError
from bt_search.scenario.loader import scenario_from_mapping


def canonical(scenario: Any, trial_keys: Collection[str], source: str) -> Any:
    """``scenario`` (a mapping) with complete ``learning`` and ``evaluation`` blocks and
    without the learning keys in ``trial_keys``; a mapping that does not load is returned
    as it is (it then differs from any that does)."""
    try:
        sc = scenario_from_mapping(scenario, source)
    except BtSearchError:
        return scenario
    learning = {k: v for k, v in sc.learning.to_dict().items() if k not in trial_keys}
    return {**sc.raw, "learning": learning, "evaluation": sc.evaluation.to_dict()}


def difference(a: Any, b: Any, where: str) -> str | None:
    """The dotted path of the first place ``a`` and ``b`` differ, with both values
    (None if equal)."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted({*a, *b}, key=str):
            d = difference(a.get(k), b.get(k), f"{where}.{k}")
            if d is not None:
                return d
        return None
    return None if a == b else f"{where} ({a!r} there, {b!r} now)"


def folder_difference(there: Mapping[str, Any], now: Mapping[str, Any], keys: Iterable[str],
                      trial_keys: Collection[str], source: str) -> str | None:
    """The first of ``keys`` in which a folder's recorded spec ``there`` and ``now`` differ,
    named by its dotted path with both values (None if none does), e.g.
    ``scenario.learning.rounds (20 there, 40 now)``; the ``scenario`` key is compared as
    runs (:func:`canonical`)."""
    for key in keys:
        a, b = there.get(key), now.get(key)
        if key == "scenario":
            a, b = canonical(a, trial_keys, source), canonical(b, trial_keys, source)
        d = difference(a, b, key)
        if d is not None:
            return d
    return None
