"""Calibration of a task's belief conditions over held-out worlds.

For a task with the optional :class:`~bt_search.tasks.base.CalibratedTask` hook, run a tree
on worlds ``seed, seed+1, ...`` and sum, per condition, the things it fired on and how many
were real; the *precision* is their ratio (None when it never fired). Work is split into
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
    """One condition over the worlds: things fired on, real ones, and their ratio."""

    condition: str
    fired: int
    real: int

    @property
    def precision(self) -> float | None:
        return self.real / self.fired if self.fired else None

    def to_dict(self) -> dict[str, Any]:
        return {"fired": self.fired, "real": self.real, "precision": self.precision}


def run_calibration(spec: str, tree_text: str, seeds: Sequence[int],
                    runtime: str = "fast") -> dict[str, list[int]]:
    """Worker entry point: ``condition -> [fired, real]`` summed over ``seeds``."""
    data = json.loads(spec)
    task = registry.make(data["task"], data["task_params"])
    if not isinstance(task, CalibratedTask):
        raise UserInputError(f"task {data['task']!r} does not report calibration (it has no "
                             f"calibration(tree, seed, runtime) method)")
    tree = parse(tree_text)
    out: dict[str, list[int]] = {}
    for seed in seeds:
        for name, (fired, real) in task.calibration(tree, int(seed), runtime).items():
            acc = out.setdefault(name, [0, 0])
            acc[0] += int(fired)
            acc[1] += int(real)
    return out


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
        for name, (fired, real) in part.items():
            acc = total.setdefault(name, [0, 0])
            acc[0] += fired
            acc[1] += real
    return [ConditionCalibration(name, f, r) for name, (f, r) in total.items()]
