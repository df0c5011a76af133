"""Transfer: one tree against each scenario's manual design, on the same held-out worlds.

For every scenario, :func:`transfer_row` runs the tree and the scenario's manual tree on
its held-out worlds ``seed, seed+1, ...`` (the same worlds for both, never training
worlds) and reports both means, the *paired* difference (tree minus manual, world by world)
with its standard error, and the normalized ratio tree / manual. :func:`format_table`
prints the rows as a Markdown table.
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

__all__ = ["TransferRow", "format_table", "transfer_row"]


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


def transfer_row(sc: Scenario, tree: Tree, episodes: int, seed: int, runtime: str = "fast",
                 executor: Executor | None = None) -> TransferRow:
    """The tree against ``sc``'s manual design on worlds ``seed .. seed + episodes - 1``."""
    manual = sc.task.manual_tree
    if manual is None:
        raise UserInputError(f"{sc.source}: task {sc.task_id!r} has no manual design to "
                             f"compare with")
    sc.check_tree(tree, "tree", run=True)
    res = held_out(sc.task_id, sc.task_params, str(tree), episodes, seed, runtime, executor)
    ref = held_out(sc.task_id, sc.task_params, str(manual), episodes, seed, runtime, executor)
    floor = held_out_floor(sc.task_id, sc.task_params, episodes, seed, runtime, executor)
    diff = np.asarray(res["rewards"]) - np.asarray(ref["rewards"])
    return TransferRow(sc.name, sc.source, res["episodes"], seed, res["mean"], res["sem"],
                       ref["mean"], ref["sem"], float(diff.mean()), standard_error(diff),
                       ratio(res["mean"], ref["mean"], floor))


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
