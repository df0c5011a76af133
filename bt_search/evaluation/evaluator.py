"""f(b): the evaluator the learner calls tens of thousands of times.

f(b) is the mean episode return over a fixed list of training seeds (common random numbers:
every candidate sees the same worlds, so f is deterministic and comparable). Results are
cached by canonical tree text; the cache counts distinct evaluations apart from hits. The
reconstructed tree b' keeps only the nodes activated in at least one of the episodes.

Work runs on any ``concurrent.futures.Executor``; what travels to a worker is text only (the
task id and parameters as JSON, the tree as canonical text), never pickled user objects.
Results are consumed in submission order, so N workers give what one gives.
"""

from __future__ import annotations

import contextlib
import gc
import json
import logging
import math
import time
import traceback
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import Executor, Future
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bt_search.errors import EvaluationError
from bt_search.evaluation.executors import cancel
from bt_search.evaluation.racing import Race, stops
from bt_search.evaluation.stats import standard_error
from bt_search.tasks import registry
from bt_search.tasks.base import Task, idle_tree
from bt_search.tree.model import Path, parse

log = logging.getLogger(__name__)

FAILED_REWARD = 0.0
"""The score of an evaluation whose episode raised, hung or killed its worker."""


@dataclass(frozen=True)
class Evaluation:
    """The result of evaluating one tree on the training seeds."""

    tree: str
    reward: float
    rewards: tuple[float, ...]
    reconstructed: str
    failed: bool = False
    error: str | None = None
    info: Mapping[str, float] = field(default_factory=dict)
    block: int = 0
    """Which set of training worlds it was evaluated on (``learning.rotate_worlds``; 0 is
    the run's first set, the only one without rotation)."""
    raced: bool = False
    """Stopped early, after ``len(rewards)`` of the episodes (:mod:`bt_search.evaluation.
    racing`): its reward is those episodes' mean."""

    def to_record(self) -> dict[str, Any]:
        rec: dict[str, Any] = {"tree": self.tree, "reward": self.reward,
                               "rewards": list(self.rewards),
                               "reconstructed": self.reconstructed}
        if self.block:
            rec["block"] = self.block
        if self.raced:
            rec["raced"] = True
        if self.failed:
            rec["failed"] = True
            rec["error"] = self.error
        return rec

    @classmethod
    def from_record(cls, rec: Mapping[str, Any]) -> Evaluation:
        return cls(str(rec["tree"]), float(rec["reward"]),
                   tuple(float(x) for x in rec.get("rewards", ())),
                   str(rec.get("reconstructed", rec["tree"])), bool(rec.get("failed", False)),
                   rec.get("error"), block=int(rec.get("block", 0)),
                   raced=bool(rec.get("raced", False)))


def training_seeds(run_seed: int, count: int, block: int = 0) -> tuple[int, ...]:
    """The K world seeds f(b) averages over, derived from the run seed (and, with rotating
    worlds, the index of the set: ``block`` 0 is the run's first set). They are drawn from
    [10^9, 2*10^9) so that they never meet held-out seeds such as 100000..100099."""
    entropy = [run_seed, 0xB7] if block == 0 else [run_seed, 0xB7, block]
    rng = np.random.default_rng(np.random.SeedSequence(entropy))
    return tuple(int(s) for s in rng.integers(10**9, 2 * 10**9, size=count))


def task_spec(task_id: str, task_params: Mapping[str, Any]) -> str:
    """The text a worker rebuilds the task from."""
    return json.dumps({"task": task_id, "task_params": task_params}, sort_keys=True)


_TASKS: dict[str, Task] = {}


def _task_for(spec: str) -> Task:
    task = _TASKS.get(spec)
    if task is None:
        data = json.loads(spec)
        task = registry.make(data["task"], data["task_params"])
        _TASKS[spec] = task
    return task


@contextlib.contextmanager
def collector_paused() -> Iterator[None]:
    """Python's cyclic garbage collector off for the block (one episode), back as it was
    after.

    An episode allocates many short-lived objects that reference counting frees, while the
    process holds long-lived ones (the task's caches, the learner's DAG and cache): each
    full collection that the episode's allocations trigger walks all of them. Paused, the
    collector runs once after the episode instead of many times during it. The episode's
    own cyclic garbage, little beside what reference counting frees, waits for that
    collection; nothing else changes, so results are bit for bit the same. What it saves:
    docs/speed.md.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def run_episodes(spec: str, tree_text: str, seeds: Sequence[int],
                 runtime: str = "fast", with_activated: bool = False,
                 race: Race | None = None) -> dict[str, Any]:
    """Worker entry point: run ``tree_text`` on every seed and summarise (plain data only;
    ``with_activated``: also the paths of the nodes any episode ticked, as lists; ``race``:
    stop early as :func:`bt_search.evaluation.racing.stops` says, ``raced`` then True)."""
    task = _task_for(spec)
    tree = parse(tree_text)
    rewards: list[float] = []
    activated: set[Path] = set()
    info: dict[str, float] = {}
    try:
        for seed in seeds:
            with collector_paused():
                result = task.episode(tree, int(seed), runtime)
            reward = float(result.reward)
            if not math.isfinite(reward):
                raise ValueError(f"episode returned a non-finite reward {reward!r}")
            rewards.append(reward)
            activated |= result.activated
            for k, v in result.info.items():
                info[k] = info.get(k, 0.0) + float(v) / len(seeds)
            if stops(race, rewards):
                break
    except Exception as e:  # an episode that raises is a failed evaluation, not a crash
        return {"failed": True, "error": _summary(e), "rewards": rewards}
    # b' is made here, where the tree is parsed already (the parent process then parses
    # nothing: with many workers it is the bottleneck)
    reconstructed = str(tree.prune(activated)) if activated else tree_text
    raced = len(rewards) < len(seeds)
    if raced:  # the means over the episodes played
        info = {k: v * len(seeds) / len(rewards) for k, v in info.items()}
    out = {"failed": False, "rewards": rewards, "reconstructed": reconstructed, "info": info,
           "raced": raced}
    if with_activated:
        out["activated"] = sorted(map(list, activated))
    return out


def _worker_died(e: BaseException) -> bool:
    """Did the worker process die (not a timeout, not an exception in the episode)?"""
    name = type(e).__name__
    return name in ("ProcessExpired", "BrokenProcessPool", "WorkerLostError",
                    "RayActorError", "WorkerCrashedError", "KilledWorker")


def _summary(e: BaseException) -> str:
    frames = traceback.extract_tb(e.__traceback__)
    where = f" at {frames[-1].filename.rsplit('/', 1)[-1]}:{frames[-1].lineno}" if frames else ""
    return f"{type(e).__name__}: {e}{where}"[:500]


class Evaluator:
    """Cached f(b) over fixed training seeds, on an executor (serial when ``None``)."""

    def __init__(self, task_id: str, task_params: Mapping[str, Any], seeds: Sequence[int],
                 executor: Executor | None = None, runtime: str = "fast",
                 timeout: float | None = None, block: int = 0):
        self.spec = task_spec(task_id, task_params)
        self.block = block
        self.seeds = tuple(int(s) for s in seeds)
        self.executor = executor
        self.runtime = runtime
        self.timeout = timeout
        self.cache: dict[str, Evaluation] = {}
        self._replay: dict[str, list[Evaluation]] = {}
        self.distinct = 0
        self.hits = 0
        self.failures = 0
        self.raced = 0
        """Distinct evaluations that stopped early (:mod:`bt_search.evaluation.racing`)."""
        self.episodes = 0
        """Episodes played (or replayed) for the distinct evaluations."""
        self.seconds = 0.0

    def preload(self, evaluations: Iterable[Evaluation]) -> None:
        """Results from an interrupted run's log (resume): when the replayed search asks for
        one of these trees it counts as a distinct evaluation, exactly as the first time, but
        is not recomputed (a tree logged twice, raced and then in full, replays in order)."""
        for ev in evaluations:
            self._replay.setdefault(ev.tree, []).append(ev)

    def _replayed(self, text: str) -> Evaluation:
        queue = self._replay[text]
        ev = queue.pop(0)
        if not queue:
            del self._replay[text]
        return ev

    def evaluate_many(self, texts: Sequence[str],
                      on_new: Callable[[Evaluation], None] | None = None,
                      race: Race | None = None) -> list[Evaluation]:
        """f(b) of each tree text, in order. New (uncached) trees are computed, on the
        executor if there is one, and reported to ``on_new`` in submission order. With
        ``race`` (:mod:`bt_search.evaluation.racing`) they may stop early; without it a
        cached raced result is computed again in full (and replaces it)."""
        out: list[Evaluation | None] = [None] * len(texts)
        pending: dict[str, list[int]] = {}
        for k, text in enumerate(texts):
            hit = self.cache.get(text)
            if hit is not None and hit.raced and race is None:
                hit = None
            if hit is not None:
                self.hits += 1
                out[k] = hit
            elif text in pending:
                self.hits += 1
                pending[text].append(k)
            else:
                pending[text] = [k]
        if pending:
            t0 = time.perf_counter()
            todo = [t for t in pending if t not in self._replay]
            computed = dict(zip(todo, self._compute(todo, race), strict=True))
            results = [self._replayed(t) if t in self._replay else computed[t]
                       for t in pending]
            self.seconds += time.perf_counter() - t0
            for (text, slots), ev in zip(pending.items(), results, strict=True):
                self.cache[text] = ev
                self.distinct += 1
                self.failures += ev.failed
                self.raced += ev.raced
                self.episodes += len(ev.rewards) if ev.raced else len(self.seeds)
                if on_new is not None:
                    on_new(ev)
                for k in slots:
                    out[k] = ev
        return [ev for ev in out if ev is not None]

    def evaluate(self, text: str) -> Evaluation:
        return self.evaluate_many([text])[0]

    def _compute(self, texts: list[str], race: Race | None = None) -> list[Evaluation]:
        if self.executor is None:
            return [self._finish(t, run_episodes(self.spec, t, self.seeds, self.runtime,
                                                 race=race))
                    for t in texts]
        executor = self.executor
        futures: list[Future[dict[str, Any]]] = [
            executor.submit(run_episodes, self.spec, t, self.seeds, self.runtime, race=race)
            for t in texts
        ]
        # a pool that kills hung tasks itself (PebbleExecutor) needs no wait limit here
        wait = None if getattr(executor, "enforces_timeout", False) else self.timeout
        out = []
        for t, fut in zip(texts, futures, strict=True):
            for attempt in (1, 2):
                try:
                    raw = fut.result(timeout=wait)
                    break
                except Exception as e:  # a timeout, a killed worker, a broken pool
                    raw = {"failed": True, "error": _summary(e), "rewards": []}
                    if isinstance(e, TimeoutError):  # given up on: free its worker
                        cancel(executor, fut)
                    if attempt == 1 and _worker_died(e):
                        log.warning("worker died evaluating %s; retrying once", t)
                        fut = executor.submit(run_episodes, self.spec, t, self.seeds,
                                              self.runtime, race=race)
                        continue
                    break
            out.append(self._finish(t, raw))
        return out

    def _finish(self, text: str, raw: Mapping[str, Any]) -> Evaluation:
        if raw.get("failed"):
            log.warning("evaluation failed: %s: %s", raw.get("error"), text)
            return Evaluation(text, FAILED_REWARD, tuple(raw.get("rewards", ())), text, True,
                              str(raw.get("error")), block=self.block)
        rewards = tuple(float(r) for r in raw["rewards"])
        reconstructed = str(raw["reconstructed"])
        return Evaluation(text, float(np.mean(rewards)), rewards, reconstructed, False, None,
                          dict(raw.get("info", {})), self.block, bool(raw.get("raced", False)))


def held_out_floor(task_id: str, task_params: Mapping[str, Any], episodes: int, seed: int,
                   runtime: str = "fast", executor: Executor | None = None) -> float:
    """The floor normalised rewards start from (:func:`~bt_search.evaluation.stats.ratio`):
    the mean reward of the task's do-nothing tree (its ``idle_tree``) on the same held-out
    worlds as :func:`held_out`, or 0 for a task without one (rewards that count what was
    done: doing nothing scores 0)."""
    idle = idle_tree(_task_for(task_spec(task_id, task_params)))
    if idle is None:
        return 0.0
    return float(held_out(task_id, task_params, str(idle), episodes, seed, runtime,
                          executor)["mean"])


def held_out(task_id: str, task_params: Mapping[str, Any], tree_text: str, episodes: int,
             seed: int, runtime: str = "fast", executor: Executor | None = None,
             activated: bool = False) -> dict[str, Any]:
    """Mean and standard error of the return over ``episodes`` held-out worlds
    ``seed, seed+1, ...`` (never the training seeds); ``activated``: also the set of paths
    of the nodes any episode ticked."""
    spec = task_spec(task_id, task_params)
    seeds = [seed + k for k in range(episodes)]
    chunks = [seeds[k:k + 10] for k in range(0, len(seeds), 10)]
    if executor is None:
        raws = [run_episodes(spec, tree_text, c, runtime, activated) for c in chunks]
    else:
        futures = [executor.submit(run_episodes, spec, tree_text, c, runtime, activated)
                   for c in chunks]
        raws = [f.result() for f in futures]
    rewards: list[float] = []
    info: dict[str, float] = {}
    for raw, chunk in zip(raws, chunks, strict=True):
        if raw.get("failed"):
            raise EvaluationError(f"{task_id}: tree '{tree_text}': an episode of worlds "
                                  f"{chunk[0]}-{chunk[-1]} failed: {raw.get('error')}")
        rewards += raw["rewards"]
        for k, v in raw.get("info", {}).items():
            info[k] = info.get(k, 0.0) + v * len(chunk) / len(seeds)
    arr = np.asarray(rewards, dtype=float)
    out = {"mean": float(arr.mean()), "sem": standard_error(arr), "episodes": len(arr),
           "seed": seed, "rewards": [float(r) for r in arr], "info": info}
    if activated:
        out["activated"] = {tuple(p) for raw in raws for p in raw["activated"]}
    return out
