"""Calibration of a task's belief conditions over held-out worlds.

For a task with the optional :class:`~bt_search.tasks.base.CalibratedTask` hook, run a tree
on worlds ``seed, seed+1, ...`` and sum, per condition, the things it fired on and how many
were real; the *precision* is their ratio (None when it never fired). A task that also
counts the things that were real where the robot believed them (``located``; its robot can
misjudge its own position) gets their ratio too, ``located_precision``. Work is split into
chunks of 10 worlds on any ``concurrent.futures.Executor``; what travels is text only.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any

from bt_search.errors import UserInputError
from bt_search.evaluation.evaluator import task_spec
from bt_search.tasks import registry
from bt_search.tasks.base import CalibratedTask
from bt_search.tree.model import parse

__all__ = ["ConditionCalibration", "calibrate", "run_calibration"]

_CHUNK = 10


@dataclass(frozen=True)
class ConditionCalibration:
    """One condition over the worlds: things fired on, real ones, and their ratio (and the
    ones real where the robot believed them, when the task counts them)."""

    condition: str
    fired: int
    real: int
    located: int | None = None

    @property
    def precision(self) -> float | None:
        return self.real / self.fired if self.fired else None

    @property
    def located_precision(self) -> float | None:
        return self.located / self.fired if self.fired and self.located is not None else None

    def to_dict(self) -> dict[str, Any]:
        out = {"fired": self.fired, "real": self.real, "precision": self.precision}
        if self.located is not None:
            out.update(located=self.located, located_precision=self.located_precision)
        return out


def run_calibration(spec: str, tree_text: str, seeds: Sequence[int],
                    runtime: str = "fast") -> dict[str, list[int]]:
    """Worker entry point: ``condition -> [fired, real]`` (or ``[fired, real, located]``, as
    the task counts) summed over ``seeds``."""
    data = json.loads(spec)
    task = registry.make(data["task"], data["task_params"])
    if not isinstance(task, CalibratedTask):
        raise UserInputError(f"task {data['task']!r} does not report calibration (it has no "
                             f"calibration(tree, seed, runtime) method)")
    tree = parse(tree_text)
    out: dict[str, list[int]] = {}
    for seed in seeds:
        for name, counts in task.calibration(tree, int(seed), runtime).items():
            _add(out, name, counts)
    return out


def _add(total: dict[str, list[int]], name: str, counts: Sequence[int]) -> None:
    """Add one part's counts of condition ``name`` into ``total``."""
    acc = total.setdefault(name, [0] * len(counts))
    for k, v in enumerate(counts):
        acc[k] += int(v)


def calibrate(task_id: str, task_params: Mapping[str, Any], tree_text: str, episodes: int,
              seed: int, runtime: str = "fast",
              executor: Executor | None = None) -> list[ConditionCalibration]:
    """Per condition, over worlds ``seed .. seed + episodes - 1``, in the task's order."""
    spec = task_spec(task_id, task_params)
    seeds = [seed + k for k in range(episodes)]
    chunks = [seeds[k:k + _CHUNK] for k in range(0, len(seeds), _CHUNK)]
    if executor is None:
        parts = [run_calibration(spec, tree_text, c, runtime) for c in chunks]
    else:
        futures = [executor.submit(run_calibration, spec, tree_text, c, runtime)
                   for c in chunks]
        parts = [f.result() for f in futures]
    total: dict[str, list[int]] = {}
    for part in parts:
        for name, counts in part.items():
            _add(total, name, counts)
    return [ConditionCalibration(name, *counts) for name, counts in total.items()]
