"""Checks of an experiment's finished trials against what was asked of them, each a line
per method for the report and the log: a method with SA of which a trial ran no SA round
(:func:`sa_warnings`: its rows are then MCDAGS's), and a trial the round limit ended before
the evaluation budget was spent (:func:`round_limit_warnings`)."""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from typing import Any

from bt_search.io.plots import display_name, row_key, split_row_key
from bt_search.search.learner import is_sa_round
from bt_search.search.methods import METHODS
from bt_search.search.settings import LearningConfig

__all__ = ["first_sa_round", "round_limit_warnings", "sa_warnings"]


def _sa_rounds(bests: Sequence[Mapping[str, Any]]) -> list[int] | None:
    """The trials' SA round counts (None when a trial predates them)."""
    counts = [int(b["sa_rounds"]) for b in bests if isinstance(b.get("sa_rounds"), int)]
    return counts if len(counts) == len(bests) else None


def first_sa_round(initial_mcdags_rounds: int) -> int:
    """The first round of a method with SA that is an SA round (:func:`is_sa_round`)."""
    return next(i for i in itertools.count(1) if is_sa_round(i, initial_mcdags_rounds))


def round_limit_warnings(found: Mapping[str, Sequence[Mapping[str, Any]]],
                         max_evaluations: int | None) -> list[str]:
    """One line per method of which a trial ended at the scenario's round limit before
    spending the ``max_evaluations`` budget (a repeated sample costs no evaluation, so
    ``rounds`` x ``samples_per_round`` samples can hold far fewer distinct ones): its rows
    are not at the budget asked for."""
    if not max_evaluations:
        return []
    out = []
    for m, bests in found.items():
        short = [b for b in bests if b.get("stopped") == "rounds"
                 and int(b["evaluations"]) < max_evaluations]
        if short:
            out.append(f"{display_name(m)} (`{m}`): {len(short)} of {len(bests)} trials "
                       f"ended at the round limit after "
                       f"{min(int(b['evaluations']) for b in short)}–"
                       f"{max(int(b['evaluations']) for b in short)} of the "
                       f"{max_evaluations} distinct evaluations (raise it: --set rounds=N)")
    return out


def sa_warnings(found: Mapping[str, Sequence[Mapping[str, Any]]],
                learning: LearningConfig) -> list[str]:
    """One line per method with SA of which a trial ran no SA round within its budget."""
    first = first_sa_round(learning.initial_mcdags_rounds)
    before = (first - 1) * learning.samples_per_round
    out = []
    for m, bests in found.items():
        counts = _sa_rounds(bests)
        annealing = METHODS[split_row_key(m)[0]].annealing
        if not annealing or not bests or counts is None or min(counts) > 0:
            continue
        none = sum(c == 0 for c in counts)
        method, variant = split_row_key(m)
        same = (f"; they are the runs of `{row_key('mcdags', variant)}`"
                if method == "mcdags-sa" else "")
        out.append(f"{display_name(m)} (`{m}`): {none} of {len(counts)} trials ran no "
                   f"SA round within the budget, so they are runs without SA{same}. "
                   f"The first SA round is round "
                   f"{first} (initial_mcdags_rounds {learning.initial_mcdags_rounds}), after "
                   f"{before} evaluations of rounds of {learning.samples_per_round} samples "
                   f"(plus any climbs): give a larger max_evaluations, or lower "
                   f"initial_mcdags_rounds or samples_per_round in the scenario")
    return out
