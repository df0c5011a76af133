"""The episode figures of ``bt-search bench``: what one episode of the task's manual tree
costs, what it spends its time on, and how it compares with another scenario's.

- :func:`episode_figures` (tasks with ``profile_episode``): per round, the episodes with the
  fast runtime, the same with py_trees, and the task's profile of the same episodes, one
  after the other (:func:`~bt_search.experiments.measure.alternate`). ``episode_ms`` and
  ``episodes_per_second(_py_trees)`` come from the plain episodes; ``episode_PART_share``
  (:data:`EPISODE_PARTS`, and ``episode_other_share`` for the rest: the loop itself) from
  the profiles of all rounds together;
  ``episode_over_pymunk(_py_trees)`` is the plain episodes' time over the time of their
  pymunk calls replayed alone (``pymunk_seconds`` of the profile: the same worlds, steps
  and queries), per round. When the profile has ``fresh_setup_seconds`` (the setup of a
  world not in the task's caches): ``fresh_setup_ms`` per world and
  ``fresh_setup_share``, its share of a fresh world's episode (fresh setup over fresh
  setup plus the profiled episode less its warm setup), what held-out evaluation on many
  worlds pays. Each episode runs as an evaluation runs it, with the collector paused
  (:func:`~bt_search.evaluation.evaluator.collector_paused`).
- :func:`compare_figures` (``--compare-scenario OTHER``): the manual tree's episodes on this
  scenario and on OTHER, alternately; ``episode_cost_ratio`` is this scenario's time per
  episode over OTHER's.
"""

from __future__ import annotations

import statistics
import time
from functools import partial
from typing import Any

from bt_search.errors import UserInputError
from bt_search.evaluation.evaluator import collector_paused
from bt_search.experiments.measure import alternate, ratios, repeats, spread
from bt_search.scenario.loader import Scenario
from bt_search.tasks.base import Task
from bt_search.tree.model import Tree

__all__ = ["EPISODE_PARTS", "compare_figures", "episode_figures", "episode_seconds",
           "manual_tree"]

EPISODE_PARTS = ("pymunk", "vehicle", "sensing", "tree", "setup")
"""The parts of an episode's time a task's ``profile_episode`` may report (``PART_seconds``):
pymunk itself (its calls replayed alone), the vehicle's Python (forces and pilot around the
steps), sensing and belief (less pymunk's queries), the tree (its leaves' logic included),
setup (building the world and binding the tree)."""


def manual_tree(sc: Scenario, flag: str) -> Tree:
    """The tree ``flag``'s figures time: the scenario's manual design (one-line error when
    its task has none)."""
    tree = sc.task.manual_tree
    if tree is None:
        raise UserInputError(f"{flag}: scenario {sc.name!r} (task {sc.task_id}) has no manual "
                             "tree to time; expected a scenario whose task has one (marine)")
    return tree


def episode_seconds(task: Task, tree: Tree, seeds: list[int], runtime: str) -> float:
    """Seconds to run ``tree``'s episodes on ``seeds``, each as an evaluation runs it (the
    collector paused: :func:`~bt_search.evaluation.evaluator.collector_paused`)."""
    t0 = time.perf_counter()
    for s in seeds:
        with collector_paused():
            task.episode(tree, s, runtime)
    return time.perf_counter() - t0


def episode_figures(sc: Scenario, quick: bool) -> dict[str, Any]:
    task = sc.task
    profile = getattr(task, "profile_episode", None)
    manual = task.manual_tree
    if profile is None or manual is None:
        return {}
    seeds = [sc.evaluation.seed + k for k in range(3 if quick else 10)]
    for s in seeds:
        profile(manual, s)  # warm the layout caches
    profiles: list[dict[str, float]] = []

    def profiled() -> float:
        total: dict[str, float] = {}
        for s in seeds:
            with collector_paused():  # as the plain episodes run
                figures = profile(manual, s)
            for k, v in figures.items():
                total[k] = total.get(k, 0.0) + float(v)
        profiles.append(total)
        return total.get("pymunk_seconds", 0.0)

    times = alternate({"fast": lambda: episode_seconds(task, manual, seeds, "fast"),
                       "py_trees": lambda: episode_seconds(task, manual, seeds, "py_trees"),
                       "profile": profiled}, repeats(quick))
    n = len(seeds)
    out: dict[str, Any] = {
        **spread("episode_ms", times["fast"], 2, 1000 / n),
        **spread("episode_ms_py_trees", times["py_trees"], 2, 1000 / n),
        "episodes_per_second": round(n / statistics.median(times["fast"]), 2),
        "episodes_per_second_py_trees": round(n / statistics.median(times["py_trees"]), 2),
        "episode_steps_per_second": round(statistics.median(
            p["steps"] / p["seconds"] for p in profiles))}
    pooled = {k: sum(p[k] for p in profiles) for k in profiles[0]}
    parts = [p for p in EPISODE_PARTS if f"{p}_seconds" in pooled]
    for part in parts:
        out[f"episode_{part}_share"] = round(pooled[f"{part}_seconds"] / pooled["seconds"], 3)
    if parts:
        out["episode_other_share"] = round(1.0 - sum(
            pooled[f"{p}_seconds"] for p in parts) / pooled["seconds"], 3)
    if "fresh_setup_seconds" in pooled:
        fresh = pooled["fresh_setup_seconds"]
        episode = pooled["seconds"] - pooled.get("setup_seconds", 0.0)
        out["fresh_setup_ms"] = round(1000 * fresh / (n * len(profiles)), 2)
        out["fresh_setup_share"] = round(fresh / (fresh + episode), 3)
    if min(times["profile"]) > 0:
        out.update(spread("episode_pymunk_ms", times["profile"], 3, 1000 / n))
        out.update(spread("episode_over_pymunk", ratios(times["fast"], times["profile"]), 2))
        out.update(spread("episode_over_pymunk_py_trees",
                          ratios(times["py_trees"], times["profile"]), 2))
    return out


def compare_figures(sc: Scenario, other: Scenario, quick: bool) -> dict[str, Any]:
    """``sc``'s manual tree's episodes against ``other``'s, alternately (fast runtime, each
    scenario's own held-out seeds)."""
    n = 8 if quick else 20
    runs = {label: partial(episode_seconds, s.task, manual_tree(s, "--compare-scenario"),
                           [s.evaluation.seed + k for k in range(n)], "fast")
            for label, s in (("this", sc), ("other", other))}
    for run in runs.values():
        run()  # warm the layout caches
    times = alternate(runs, repeats(quick))
    return {"compare_scenario": other.name,
            **spread("compare_episode_ms", times["this"], 2, 1000 / n),
            **spread("compare_episode_ms_other", times["other"], 2, 1000 / n),
            **spread("episode_cost_ratio", ratios(times["this"], times["other"]), 3)}
