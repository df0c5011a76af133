"""Checks of an experiment's finished trials against what was asked of them, each a line
per method for the report and the log: a method with SA of which a trial ran no SA round
(:func:`sa_warnings`: its rows are then MCDAGS's), and a trial the round limit ended before
the evaluation budget was spent (:func:`round_limit_warnings`), and a settings variant's
row that is its method's own runs (:func:`same_run_notes`)."""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from typing import Any

from bt_search.io.plots import display_name, row_key, split_row_key
from bt_search.search.learner import is_sa_round
from bt_search.search.methods import METHODS
from bt_search.search.settings import LearningConfig

__all__ = ["first_sa_round", "round_limit_warnings", "sa_warnings", "same_run_notes"]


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
        without = [b for b, c in zip(bests, counts, strict=True) if c == 0]
        method, variant = split_row_key(m)
        same = (f"; they are the runs of `{row_key('mcdags', variant)}`"
                if method == "mcdags-sa" else "")
        early = sum(b.get("stopped") == "target" for b in without)
        why = ("" if not early else
               f" ({'all' if early == len(without) else early} of them reached the stop "
               f"reward first)")
        advice = ("" if early == len(without) else
                  ": give a larger max_evaluations, or lower initial_mcdags_rounds or "
                  "samples_per_round in the scenario")
        out.append(f"{display_name(m)} (`{m}`): {len(without)} of {len(counts)} trials ran "
                   f"no SA round{why}, so they are runs without SA{same}. "
                   f"The first SA round is round "
                   f"{first} (initial_mcdags_rounds {learning.initial_mcdags_rounds}), after "
                   f"{before} evaluations of rounds of {learning.samples_per_round} samples "
                   f"(plus any climbs){advice}")
    return out


def same_run_notes(found: Mapping[str, Sequence[Mapping[str, Any]]],
                   curves: Mapping[str, tuple[Any, Any]]) -> list[str]:
    """One line per variant row (``METHOD@VARIANT``) every trial of which is its method's
    own run, trial by trial (the same best-so-far curve, tree and reward): the variant's
    settings are ones the method does not read, so the row repeats the method's."""
    out = []
    for key, bests in found.items():
        method, variant = split_row_key(key)
        if variant == "ours" or method not in found or not bests:
            continue
        own = {b["trial"]: b for b in found[method]}
        if all(b["trial"] in own and _same_run(b, own[b["trial"]], curves) for b in bests):
            out.append(f"{display_name(key)} (`{key}`): each of its {len(bests)} trials is the "
                       f"run of `{method}` (same curve, tree and reward): {method} does not "
                       f"read the {variant} variant's settings")
    return out


def _same_run(a: Mapping[str, Any], b: Mapping[str, Any],
              curves: Mapping[str, tuple[Any, Any]]) -> bool:
    (xa, ya), (xb, yb) = curves[a["folder"]], curves[b["folder"]]
    return (a["tree"] == b["tree"] and a["reward"] == b["reward"]
            and list(xa) == list(xb) and list(ya) == list(yb))
