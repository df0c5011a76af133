"""What each kind of round did in a learner run: the figures behind "SA helps / hurts".

The learner reports every round it ran (``Learner.on_round``); a search-benchmark trial
keeps a compact copy of each (:func:`round_record`). :func:`summarise_rounds` reads them
per method:

- ``sa_rounds``: SA rounds that ran (an SA round without a best tree or retained subtree
  falls back to the method's search and is counted as a search round);
- ``sa_improved``: those whose result beat the best tree so far (SA starts from it, so an
  SA round either improves the incumbent or returns nothing);
- ``sa_share``: the share of the distinct evaluations the trials' rounds made that SA
  rounds made (the improvement reference's evaluation and the re-scores on new training
  worlds belong to no round);
- ``sa_reset``: SA rounds at whose end the retained set was cleared (an SA round that
  does not improve counts towards ``shortcut_reset`` like a search round that does not);
- ``epoch_search_rounds``: the mean number of search (MCDAGS/MCTS) rounds in an epoch of
  the retained set that a reset ended, and ``resets``, how many epochs a reset ended.
"""

from __future__ import annotations

import statistics
from collections.abc import Mapping, Sequence
from typing import Any

ROUND_KEYS = ("search", "distinct", "best_before", "best_reward", "reset")
"""The fields of a learner round record a trial keeps."""


def round_record(record: Mapping[str, Any]) -> dict[str, Any]:
    """The compact copy of one ``on_round`` record (:data:`ROUND_KEYS`)."""
    return {k: record.get(k) for k in ROUND_KEYS}


def _improved(r: Mapping[str, Any]) -> bool:
    before = r.get("best_before")
    return before is not None and r["best_reward"] > before


def summarise_rounds(rounds_by_trial: Sequence[Sequence[Mapping[str, Any]]]
                     ) -> dict[str, Any]:
    """The figures of the module docstring over the trials' round records."""
    sa = [r for rounds in rounds_by_trial for r in rounds if r["search"] == "sa"]
    total = sum(r["distinct"] for rounds in rounds_by_trial for r in rounds)
    epochs: list[int] = []
    for rounds in rounds_by_trial:
        searched = 0
        for r in rounds:
            if r["search"] != "sa":
                searched += 1
            if r.get("reset"):
                epochs.append(searched)
                searched = 0
    return {
        "sa_rounds": len(sa),
        "sa_improved": sum(map(_improved, sa)),
        "sa_share": sum(r["distinct"] for r in sa) / total if total else 0.0,
        "sa_reset": sum(bool(r.get("reset")) for r in sa),
        "resets": len(epochs),
        "epoch_search_rounds": statistics.fmean(epochs) if epochs else None,
    }


def format_rounds_table(rows: Sequence[tuple[str, Mapping[str, Any]]]) -> str:
    """``(method, summarise_rounds(...))`` rows as a Markdown table."""
    lines = ["| method | SA rounds | SA rounds that improved the best | share of evaluations "
             "in SA rounds | resets (after an SA round) | search rounds per epoch |",
             "| --- | ---: | ---: | ---: | ---: | ---: |"]
    for method, s in rows:
        per = s["epoch_search_rounds"]
        lines.append(f"| {method} | {s['sa_rounds']} | {s['sa_improved']} | "
                     f"{100 * s['sa_share']:.0f}% | {s['resets']} ({s['sa_reset']}) | "
                     f"{'-' if per is None else f'{per:.2f}'} |")
    return "\n".join(lines)


def rounds_section(rows: Sequence[Mapping[str, Any]]) -> str:
    """What ``bench --search`` prints under its table about the SA rounds of its rows
    (:func:`~bt_search.experiments.search_bench.summarise`): a heading and
    :func:`format_rounds_table` over the methods whose trials ran SA rounds; "" if none
    did (or their trials predate the records)."""
    annealed = [(r["method"], r["rounds"]) for r in rows
                if r.get("rounds") is not None and r["rounds"]["sa_rounds"]]
    if not annealed:
        return ""
    return ("\nWhat the SA rounds did (docs/results/fig4-multiplication/README.md):\n"
            + format_rounds_table(annealed))
