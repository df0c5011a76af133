"""``bt-search bench``: speed figures measured side by side in one run, as ratios where possible.

- ``runtime_speedup``: ticks per second of the fast runtime over py_trees, same trees, same
  scripted leaves (on the task's manual tree when it has one, and on random grammar trees);
- ``episode_*`` (tasks with ``profile_episode``): simulated steps per second, episodes per
  second, the shares of episode time in its parts (``episode_PART_share``, see
  :data:`EPISODE_PARTS`), and ``episode_over_pymunk`` (a full episode with the fast runtime
  over pymunk's own calls of the same episode, replayed alone; ``_py_trees``: with the
  py_trees runtime);
- ``parallel_speedup``: distinct evaluations per second with all cores over one worker;
- ``executor_overhead_ms``: round-trip cost of a trivial task per executor in flight
  (process pool, Dask, Ray when installed);
- ``peak_rss_mb``: peak memory of a default ``learn`` run (bounded by a small budget).
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import Executor
from typing import Any

import numpy as np

from bt_search.evaluation.evaluator import Evaluator, training_seeds
from bt_search.evaluation.executors import default_workers, make_executor
from bt_search.grammar.core import make_grammar
from bt_search.grammar.rollout import random_tree
from bt_search.runtime.leaf import Status
from bt_search.runtime.runner import build_runner
from bt_search.scenario.loader import Scenario, load_scenario
from bt_search.tree.model import Kind, Tree

log = logging.getLogger(__name__)


class _Cheap:
    """A leaf whose statuses follow a fixed cycle: the cost is all in the runtime."""

    __slots__ = ("i", "statuses")

    def __init__(self, statuses: list[Status]):
        self.statuses = statuses
        self.i = 0

    def tick(self) -> Status:
        self.i += 1
        return self.statuses[self.i % len(self.statuses)]

    def halt(self) -> None:
        return None


def _leaf_factory(rng: np.random.Generator) -> Callable[[Kind, str], _Cheap]:
    def make(kind: Kind, name: str) -> _Cheap:
        choices = [Status.SUCCESS, Status.FAILURE] + ([Status.RUNNING] if kind is Kind.ACTION
                                                      else [])
        return _Cheap([choices[int(k)] for k in rng.integers(len(choices), size=17)])
    return make


def ticks_per_second(tree: Tree, runtime: str, ticks: int) -> float:
    runner = build_runner(tree, _leaf_factory(np.random.default_rng(0)), runtime)
    t0 = time.perf_counter()
    for _ in range(ticks):
        runner.tick()
    return ticks / (time.perf_counter() - t0)


def runtime_figures(sc: Scenario, quick: bool) -> dict[str, Any]:
    out: dict[str, Any] = {}
    trees: dict[str, list[Tree]] = {}
    manual = sc.task.manual_tree
    if manual is not None:
        trees["manual"] = [manual]
    g = make_grammar("structured", sc.groups, sc.default_action)
    rng = np.random.default_rng(1)
    trees["random"] = [random_tree(g, rng) for _ in range(10 if quick else 40)]
    for label, group in trees.items():
        ticks = 300 if quick else 2000
        fast = sum(ticks_per_second(t, "fast", ticks * 4) for t in group) / len(group)
        ref = sum(ticks_per_second(t, "py_trees", ticks) for t in group) / len(group)
        out[f"runtime_speedup_{label}"] = round(fast / ref, 1)
        out[f"ticks_per_second_fast_{label}"] = round(fast)
        out[f"ticks_per_second_py_trees_{label}"] = round(ref)
    out["runtime_speedup"] = min(v for k, v in out.items() if k.startswith("runtime_speedup_"))
    return out


EPISODE_PARTS = ("pymunk", "vehicle", "sensing", "tree", "setup")
"""The parts of an episode's time a task's ``profile_episode`` may report (``PART_seconds``):
pymunk itself (its calls replayed alone), the vehicle's Python, sensing and belief (less
pymunk's queries), the tree (leaves included), setup (world and tree binding)."""


def episode_figures(sc: Scenario, quick: bool) -> dict[str, Any]:
    task = sc.task
    profile = getattr(task, "profile_episode", None)
    manual = task.manual_tree
    if profile is None or manual is None:
        return {}
    seeds = [sc.evaluation.seed + k for k in range(3 if quick else 10)]
    for s in seeds[:2]:
        profile(manual, s)  # warm the layout caches
    total: dict[str, float] = {}
    for s in seeds:
        for k, v in profile(manual, s).items():
            total[k] = total.get(k, 0.0) + float(v)
    t0 = time.perf_counter()
    for s in seeds:
        task.episode(manual, s, "fast")
    plain = (time.perf_counter() - t0) / len(seeds)
    t0 = time.perf_counter()
    for s in seeds[:3]:
        task.episode(manual, s, "py_trees")
    reference = (time.perf_counter() - t0) / len(seeds[:3])
    secs = total["seconds"]
    out: dict[str, Any] = {
        "episode_steps_per_second": round(total["steps"] / secs),
        "episodes_per_second": round(1.0 / plain, 2),
        "episodes_per_second_py_trees": round(1.0 / reference, 2),
        "episode_ms": round(plain * 1000, 2),
    }
    shares = {p: total[f"{p}_seconds"] / secs for p in EPISODE_PARTS if f"{p}_seconds" in total}
    for part, share in shares.items():
        out[f"episode_{part}_share"] = round(share, 3)
    if shares:
        out["episode_other_share"] = round(1.0 - sum(shares.values()), 3)
    if total.get("pymunk_seconds", 0.0) > 0:
        pymunk = total["pymunk_seconds"] / len(seeds)
        out["episode_over_pymunk"] = round(plain / pymunk, 2)
        out["episode_over_pymunk_py_trees"] = round(reference / pymunk, 2)
    return out


def _trivial(x: int) -> int:
    return x + 1


def executor_overhead_ms(ex: Executor, n: int) -> float:
    list(ex.map(_trivial, range(20)))  # warm up
    t0 = time.perf_counter()
    futures = [ex.submit(_trivial, i) for i in range(n)]
    for f in futures:
        f.result()
    return (time.perf_counter() - t0) / n * 1000


def _quiet_clusters() -> None:
    """Keep Dask's INFO lines (a local cluster logs dozens) and Ray's off the benchmark's output, in
    this process and in the worker processes it starts."""
    os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "warning")
    for name in ("distributed", "dask", "ray"):
        logging.getLogger(name).setLevel(logging.WARNING)


def executor_figures(quick: bool, workers: int) -> dict[str, Any]:
    out: dict[str, Any] = {}
    n = 200 if quick else 1000
    _quiet_clusters()
    for kind in ("process", "dask", "ray"):
        try:
            with make_executor(kind, workers) as ex:
                if ex is None:
                    continue
                out[f"executor_overhead_ms_{kind}"] = round(executor_overhead_ms(ex, n), 3)
        except Exception as e:  # an extra that is not installed, or a cluster that fails
            out[f"executor_overhead_ms_{kind}"] = f"unavailable: {type(e).__name__}: {e}"[:120]
    return out


def parallel_figures(sc: Scenario, quick: bool, workers: int) -> dict[str, Any]:
    g = make_grammar("structured", sc.groups, sc.default_action)
    rng = np.random.default_rng(2)
    n = 40 if quick else 160
    texts = list(dict.fromkeys(str(random_tree(g, rng)) for _ in range(n * 2)))[:n]
    seeds = training_seeds(sc.seed, sc.learning.episodes_per_evaluation)
    rates = {}
    for w in (1, workers):
        with make_executor("process" if w > 1 else "serial", w) as ex:
            ev = Evaluator(sc.task_id, sc.task_params, seeds, ex)
            if ex is not None:
                ex.submit(_trivial, 0).result()
            t0 = time.perf_counter()
            ev.evaluate_many(texts)
            rates[w] = len(texts) / (time.perf_counter() - t0)
    return {"evaluations_per_second_1_worker": round(rates[1], 1),
            f"evaluations_per_second_{workers}_workers": round(rates[workers], 1),
            "parallel_speedup": round(rates[workers] / rates[1], 2), "workers": workers}


def memory_figures(scenario_path: str, quick: bool) -> dict[str, Any]:
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run")
        budget = "200" if quick else "1000"
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "bt_search", "learn", scenario_path, "--out", out,
                        "--quiet", "--max-evaluations", budget, "--executor", "serial"],
                       check=True, capture_output=True, timeout=3600)
        seconds = time.perf_counter() - t0
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return {"peak_rss_mb": round(max(peak, before) / 1024, 1),
            "learn_evaluations_measured": int(budget), "learn_seconds_measured": round(seconds, 2)}


TARGETS: dict[str, tuple[str, float]] = {
    "runtime_speedup": (">=", 20.0), "episode_over_pymunk": ("<=", 3.0),
    "executor_overhead_ms_process": ("<", 1.0), "parallel_speedup": (">=", 1.8)}
"""The project's speed targets (the README's Results): figure -> (comparison, bound)."""


def target_lines(figures: dict[str, Any]) -> list[str]:
    """One line per target: the figure, the target and whether it is met (or not measured:
    ``parallel_speedup`` needs 2 cores, ``episode_over_pymunk`` a task that profiles)."""
    compare = {">=": float.__ge__, "<=": float.__le__, "<": float.__lt__}
    lines = []
    for key, (op, bound) in TARGETS.items():
        value = figures.get(key)
        if not isinstance(value, int | float):
            verdict = "not measured here"
        else:
            verdict = "met" if compare[op](float(value), bound) else "MISSED"
        lines.append(f"{key}: {value if value is not None else '-'} (target {op} {bound:g}: "
                     f"{verdict})")
    return lines


def run_bench(args: argparse.Namespace) -> dict[str, Any]:
    sc = load_scenario(args.scenario)
    workers = args.workers or default_workers()
    figures: dict[str, Any] = {"scenario": sc.name, "cores": default_workers()}
    figures.update(runtime_figures(sc, args.quick))
    figures.update(episode_figures(sc, args.quick))
    figures.update(parallel_figures(sc, args.quick, workers))
    figures.update(executor_figures(args.quick, workers))
    figures.update(memory_figures(args.scenario, args.quick))
    json.dumps(figures)  # figures are plain data
    return figures
