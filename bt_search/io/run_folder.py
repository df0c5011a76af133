"""The output folder of a learn run.

``run.json`` (what was asked: the scenario as given plus overrides; written first),
``progress.jsonl`` (one JSON object per distinct evaluation, append-only; it is also the
checkpoint's data: a resumed run replays the search with these results cached, which is
what makes a resumed run identical to an uninterrupted one), ``checkpoint.json`` (where the
run stands, atomically rewritten at every round end and every ``every`` evaluations),
``best.json``, ``best.xml`` (BehaviorTree.CPP v4), ``best-tree.png`` and
``convergence.png``. Every file but the log is replaced atomically. ``.lock`` is held by
the run using the folder: a second run there is refused.

Durability (fsync) policy: the log is fsynced at every round end and before every
checkpoint, so what a checkpoint (and best.json) reports is on disk first; every atomic
replace also fsyncs the folder. A power cut loses at most the evaluations logged since the
last checkpoint, which a resumed run recomputes identically (it tolerates a torn last line).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping
from typing import Any

from bt_search.errors import RunFolderError, UserInputError
from bt_search.evaluation.evaluator import Evaluation
from bt_search.io.files import (
    FolderLock,
    JsonlWriter,
    atomic_write_bytes,
    atomic_write_json,
    read_jsonl,
    read_versioned_json,
)

RUN = "run.json"
PROGRESS = "progress.jsonl"
CHECKPOINT = "checkpoint.json"
BEST = "best.json"
LOCK = ".lock"
FORMAT_VERSION = 1


class ResumeMismatch(UserInputError):
    """A resumed run diverged from its log (different code or settings)."""


def check_new_folder(path: str) -> None:
    """Refuse an output folder that exists and is not empty (nothing is written)."""
    if os.path.exists(path):
        if not os.path.isdir(path):
            raise RunFolderError(path, "exists and is not a folder")
        if [name for name in os.listdir(path) if name != LOCK]:
            if os.path.exists(os.path.join(path, RUN)):
                raise RunFolderError(path, "a run is already there; resume it, or choose "
                                           "another folder")
            raise RunFolderError(path, "exists, is not empty and is not a run")


def read_run(path: str) -> dict[str, Any]:
    """The ``run.json`` of a run folder (to resume it)."""
    run_file = os.path.join(path, RUN)
    if not os.path.isdir(path):
        raise RunFolderError(path, "no such folder")
    if not os.path.exists(run_file):
        raise RunFolderError(path, f"not a run folder (no {RUN})")
    return read_versioned_json(run_file, FORMAT_VERSION, "a run file")


class RunFolder:
    """Writes a run's files; subscribe :meth:`on_evaluation` and :meth:`on_round`."""

    def __init__(self, path: str, run: Mapping[str, Any], every: int = 500):
        self.path = path
        self.run = dict(run)
        self.every = every
        self.previous: list[dict[str, Any]] = []
        self._writer: JsonlWriter | None = None
        self.count = 0
        self.last_round: dict[str, Any] = {}
        self._lock: FolderLock | None = None
        self.clock: Callable[[], float] | None = None
        """The run's search time so far (``Learner.elapsed_seconds``), kept in checkpoints."""

    def lock(self) -> None:
        """Take the folder's lock (:meth:`start` and :meth:`resume` do): a second run in the
        same folder is refused in one line. Held until :meth:`release` or until this object
        is dropped, so it covers the outputs written after the log is closed."""
        if self._lock is None:
            self._lock = FolderLock(self.path, LOCK, "another bt-search run")

    def release(self) -> None:
        if self._lock is not None:
            self._lock.release()
            self._lock = None

    def start(self) -> None:
        """A new run: create the folder and write run.json."""
        os.makedirs(self.path, exist_ok=True)
        self.lock()
        atomic_write_json(os.path.join(self.path, RUN), self.run)
        self._writer = JsonlWriter(os.path.join(self.path, PROGRESS), truncate_at=0)

    def resume(self) -> list[Evaluation]:
        """An interrupted run: read its log (dropping a torn last line) and return the
        evaluations to preload; the replay's first records are checked, not rewritten."""
        self.lock()
        records, good = read_jsonl(os.path.join(self.path, PROGRESS))
        self.previous = records
        self._writer = JsonlWriter(os.path.join(self.path, PROGRESS), truncate_at=good)
        return [Evaluation.from_record(r) for r in records]

    def write_run(self, run: Mapping[str, Any]) -> None:
        """Replace ``run.json`` (a resume that changes the budget records the new one)."""
        self.run = dict(run)
        atomic_write_json(os.path.join(self.path, RUN), self.run)

    def spent_seconds(self) -> float:
        """The search time the last checkpoint recorded (0 when none did: a run from
        before checkpoints kept it, or one killed before its first checkpoint)."""
        try:
            with open(os.path.join(self.path, CHECKPOINT), encoding="utf-8") as f:
                data = json.load(f)
        except (OSError, ValueError):
            return 0.0
        seconds = data.get("seconds") if isinstance(data, dict) else None
        return float(seconds) if isinstance(seconds, int | float) and seconds > 0 else 0.0

    def on_evaluation(self, record: dict[str, Any]) -> None:
        self.count += 1
        if self.count <= len(self.previous):
            old = self.previous[self.count - 1]
            if old.get("tree") != record["tree"] or old.get("reward") != record["reward"]:
                raise ResumeMismatch(
                    f"{self.path}: the resumed run diverged from its log at evaluation "
                    f"{self.count}; was the code or the scenario changed?")
            return
        assert self._writer is not None
        self._writer.write(record)
        if self.count % self.every == 0:
            self.checkpoint(record, done=False)

    def on_round(self, record: dict[str, Any]) -> None:
        self.last_round = record
        if self.count >= len(self.previous):
            self.checkpoint(record, done=False)

    def checkpoint(self, record: Mapping[str, Any], done: bool,
                   seconds: float | None = None) -> None:
        """Make the log durable, then record where the run stands (atomically): with the
        search time so far, ``seconds`` or the :attr:`clock`'s, which a resume counts
        towards ``max_seconds``."""
        if self._writer is not None:
            self._writer.sync()
        if seconds is None and self.clock is not None:
            seconds = self.clock()
        state = {"evaluations": self.count, "round": record.get("round"),
                 "best_reward": record.get("best_reward"), "done": done}
        if seconds is not None:
            state["seconds"] = round(seconds, 3)
        atomic_write_json(os.path.join(self.path, CHECKPOINT), state)

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()

    def write_best(self, best: Mapping[str, Any]) -> None:
        atomic_write_json(os.path.join(self.path, BEST), dict(best))

    def write_file(self, name: str, data: bytes) -> None:
        atomic_write_bytes(os.path.join(self.path, name), data)

    def records(self) -> list[dict[str, Any]]:
        return read_jsonl(os.path.join(self.path, PROGRESS))[0]
