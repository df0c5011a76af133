"""Transfer: one tree against each scenario's manual design, on the same held-out worlds.

For every scenario, :func:`transfer_row` runs the tree, and :func:`reference` the
scenario's manual tree, on its held-out worlds ``seed, seed+1, ...`` (the same worlds for
both, never training worlds); the row reports both means, the *paired* difference (tree
minus manual, world by world) with its standard error, and the normalized ratio tree /
manual. :func:`format_table` prints the rows as a Markdown table.

With several trees (:func:`transfer_matrix`, :func:`format_matrix`): one row per scenario
the trees were learned on (a run's ``best.json`` names it,
:func:`~bt_search.io.tree_files.learned_on`; a tree
without one is its own row), one column per scenario evaluated on, and in each cell the
mean over the row's trees of the normalized ratio, with its standard error over the trees,
and of the paired difference.
"""

from __future__ import annotations

from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from bt_search.errors import UserInputError
from bt_search.evaluation.evaluator import held_out, held_out_floor
from bt_search.evaluation.stats import ratio, standard_error
from bt_search.scenario.loader import Scenario
from bt_search.tree.model import Tree

__all__ = ["Reference", "TransferRow", "format_matrix", "format_table", "matrix_record",
           "reference", "transfer_matrix", "transfer_row"]


@dataclass(frozen=True)
class TransferRow:
    """One scenario: the tree and the manual design on the same ``episodes`` worlds."""

    scenario: str
    source: str
    episodes: int
    seed: int
    mean: float
    sem: float
    manual_mean: float
    manual_sem: float
    difference: float
    """Mean of (tree - manual), world by world."""
    difference_sem: float
    normalized: float | None
    """mean / manual_mean (None when the manual mean is 0)."""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True)
class Reference:
    """The manual design on a scenario's worlds, and the floor normalized rewards start from
    there: what every tree's row on those worlds is set against (:func:`reference`), so
    several trees share one run of it."""

    rewards: tuple[float, ...]
    mean: float
    sem: float
    floor: float


def reference(sc: Scenario, episodes: int, seed: int, runtime: str = "fast",
              executor: Executor | None = None) -> Reference:
    """``sc``'s manual design and floor on worlds ``seed .. seed + episodes - 1``."""
    manual = sc.task.manual_tree
    if manual is None:
        raise UserInputError(f"{sc.source}: task {sc.task_id!r} has no manual design to "
                             f"compare with")
    ref = held_out(sc.task_id, sc.task_params, str(manual), episodes, seed, runtime, executor)
    floor = held_out_floor(sc.task_id, sc.task_params, episodes, seed, runtime, executor)
    return Reference(tuple(ref["rewards"]), ref["mean"], ref["sem"], floor)


def transfer_row(sc: Scenario, tree: Tree, episodes: int, seed: int, against: Reference,
                 runtime: str = "fast", executor: Executor | None = None) -> TransferRow:
    """The tree against ``sc``'s manual design on worlds ``seed .. seed + episodes - 1``:
    ``against``, the :func:`reference` of those worlds (made once for several trees)."""
    sc.check_tree(tree, "tree", run=True)
    res = held_out(sc.task_id, sc.task_params, str(tree), episodes, seed, runtime, executor)
    diff = np.asarray(res["rewards"]) - np.asarray(against.rewards)
    return TransferRow(sc.name, sc.source, res["episodes"], seed, res["mean"], res["sem"],
                       against.mean, against.sem, float(diff.mean()), standard_error(diff),
                       ratio(res["mean"], against.mean, against.floor))


def format_table(rows: Sequence[TransferRow]) -> str:
    """The rows as a Markdown table."""
    lines = ["| scenario | worlds | tree | manual | paired difference | normalized |",
             "| --- | --- | ---: | ---: | ---: | ---: |"]
    for r in rows:
        norm = "-" if r.normalized is None else f"{r.normalized:.2f}"
        lines.append(f"| {r.scenario} | {r.seed}-{r.seed + r.episodes - 1} | "
                     f"{r.mean:.2f} ± {r.sem:.2f} | {r.manual_mean:.2f} ± {r.manual_sem:.2f} | "
                     f"{r.difference:+.2f} ± {r.difference_sem:.2f} | {norm} |")
    return "\n".join(lines)


def transfer_matrix(labels: Sequence[str],
                    rows: Sequence[Sequence[TransferRow]]) -> list[dict[str, Any]]:
    """``rows[k]``: tree ``k``'s rows (one per scenario, the same scenarios in the same order
    for every tree); ``labels[k]``: what it was learned on. One entry per label in the order
    first seen: ``learned_on``, ``trees`` and per scenario ``cells`` (``scenario``,
    ``normalized`` and ``normalized_sem`` over the trees, ``difference``)."""
    out: dict[str, list[Sequence[TransferRow]]] = {}
    for label, tree_rows in zip(labels, rows, strict=True):
        out.setdefault(label, []).append(tree_rows)
    matrix = []
    for label, group in out.items():
        cells = []
        for j, first in enumerate(group[0]):
            norms = [r[j].normalized for r in group]
            known = [x for x in norms if x is not None]
            cells.append({
                "scenario": first.scenario,
                "normalized": float(np.mean(known)) if len(known) == len(norms) else None,
                "normalized_sem": (standard_error(np.asarray(known))
                                   if len(known) == len(norms) and len(known) > 1 else None),
                "difference": float(np.mean([r[j].difference for r in group]))})
        matrix.append({"learned_on": label, "trees": len(group), "cells": cells})
    return matrix


def format_matrix(matrix: Sequence[dict[str, Any]]) -> str:
    """:func:`transfer_matrix` as a Markdown table; the scenario a row was learned on in
    bold."""
    names = [c["scenario"] for c in matrix[0]["cells"]] if matrix else []
    lines = ["| learned on (trees) | " + " | ".join(names) + " |",
             "| --- |" + " ---: |" * len(names)]
    for m in matrix:
        texts = []
        for c in m["cells"]:
            norm, sem = c["normalized"], c["normalized_sem"]
            text = ("-" if norm is None else f"{norm:.2f}"
                    + ("" if sem is None else f" ± {sem:.2f}")) + f" ({c['difference']:+.2f})"
            texts.append(f"**{text}**" if c["scenario"] == m["learned_on"] else text)
        lines.append(f"| {m['learned_on']} ({m['trees']}) | " + " | ".join(texts) + " |")
    return "\n".join(lines)


def matrix_record(trees: Sequence[str], labels: Sequence[str],
                  rows: Sequence[Sequence[TransferRow]]) -> dict[str, Any]:
    """The JSON of a transfer of several trees: the :func:`transfer_matrix` and each tree's
    own rows."""
    return {"matrix": transfer_matrix(labels, rows), "trees": [
        {"tree": t, "learned_on": label, "rows": [r.to_dict() for r in tree_rows]}
        for t, label, tree_rows in zip(trees, labels, rows, strict=True)]}
