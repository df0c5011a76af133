"""Watching the trials of an experiment from their run folders, for a progress display.

A thread reads what each trial's ``progress.jsonl`` gained since its last look (whichever
process writes it) and whether its ``best.json`` exists (the trial finished), and every
``interval`` seconds hands a :class:`TrialsSnapshot` to a callback: trials done of all,
the best reward so far per method, the estimated share of the work done and an ETA. It
only reads files, so it works the same for trials in worker processes and in this one.
:class:`TrialsView` shows the snapshots on stderr.
"""

from __future__ import annotations

import json
import os
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from bt_search.io.progress import ProgressBar, RunProgress
from bt_search.io.run_folder import BEST, PROGRESS


@dataclass
class WatchedTrial:
    """One trial to watch: its method, number, folder and progress estimate."""

    method: str
    trial: int
    folder: str
    progress: RunProgress
    offset: int = 0
    best: float | None = None
    finished: bool = False


@dataclass(frozen=True)
class TrialsSnapshot:
    """Where the watched trials stand. ``done``/``total`` count this session's trials plus
    ``skipped`` ones finished before; ``best`` is the best training reward so far per
    method; ``fraction`` the share of this session's work done; ``eta`` seconds (None
    until it can be told); ``finished`` the trials that finished since the last snapshot."""

    done: int
    total: int
    skipped: int
    best: dict[str, float] = field(default_factory=dict)
    fraction: float = 0.0
    elapsed: float = 0.0
    eta: float | None = None
    finished: tuple[tuple[str, int, float | None], ...] = ()


class TrialWatch:
    """Calls ``report(snapshot)`` every ``interval`` s while running, and once at :meth:`stop`."""

    def __init__(self, trials: Sequence[WatchedTrial], skipped: int,
                 report: Callable[[TrialsSnapshot], None], interval: float = 0.5):
        self.trials = list(trials)
        self.skipped = skipped
        self.report = report
        self.interval = interval
        self.started = time.monotonic()
        self._start_fraction: float | None = None
        self._halt = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="trial-watch", daemon=True)

    def __enter__(self) -> TrialWatch:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def stop(self) -> None:
        if not self._halt.is_set():
            self._halt.set()
            self._thread.join(timeout=5)
            self.report(self.snapshot())

    def _loop(self) -> None:
        while not self._halt.wait(self.interval):
            self.report(self.snapshot())

    def _read(self, t: WatchedTrial) -> None:
        path = os.path.join(t.folder, PROGRESS)
        try:
            with open(path, "rb") as f:
                f.seek(t.offset)
                data = f.read()
        except OSError:
            return
        end = data.rfind(b"\n")
        if end < 0:
            return
        for line in data[:end].split(b"\n"):
            try:
                rec = json.loads(line)
            except ValueError:
                continue
            if isinstance(rec, dict):
                t.progress.update(rec)
                reward = rec.get("best_reward")
                if isinstance(reward, int | float):
                    t.best = float(reward) if t.best is None else max(t.best, float(reward))
        t.offset += end + 1

    def snapshot(self) -> TrialsSnapshot:
        finished: list[tuple[str, int, float | None]] = []
        best: dict[str, float] = {}
        work = 0.0
        for t in self.trials:
            if not t.finished:
                self._read(t)
                if os.path.exists(os.path.join(t.folder, BEST)):
                    t.finished = True
                    finished.append((t.method, t.trial, t.best))
            work += 1.0 if t.finished else t.progress.fraction
            if t.best is not None:
                best[t.method] = max(best.get(t.method, t.best), t.best)
        fraction = work / len(self.trials) if self.trials else 1.0
        if self._start_fraction is None:
            self._start_fraction = fraction
        elapsed = time.monotonic() - self.started
        gained = fraction - self._start_fraction
        eta = elapsed * (1.0 - fraction) / gained if gained > 0.01 else None
        return TrialsSnapshot(sum(t.finished for t in self.trials) + self.skipped,
                              len(self.trials) + self.skipped, self.skipped, best, fraction,
                              elapsed, eta, tuple(finished))


class TrialsView:
    """Shows an experiment's :class:`~bt_search.io.trial_watch.TrialsSnapshot` s on stderr:
    a bar with trials done, the best reward so far per method and an ETA on a terminal;
    elsewhere one line per finished trial."""

    def __init__(self, terminal: bool):
        self.terminal = terminal
        self.bar: Any = None

    def __call__(self, snap: TrialsSnapshot) -> None:
        if not self.terminal:
            for method, trial, best in snap.finished:
                shown = "-" if best is None else f"{best:.4g}"
                sys.stderr.write(f"trial done ({snap.done}/{snap.total}): {method} trial "
                                 f"{trial}, best training reward {shown}\n")
            sys.stderr.flush()
            return
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(total=ProgressBar.STEPS, dynamic_ncols=True,
                            bar_format="{percentage:3.0f}%|{bar}| {desc}")
        bests = " ".join(f"{m} {r:.4g}" for m, r in snap.best.items())
        eta = "?" if snap.eta is None else _clock(snap.eta)
        self.bar.set_description_str(f"trials {snap.done}/{snap.total}, ETA {eta}; best: "
                                     f"{bests or '-'}", refresh=False)
        self.bar.update(round(snap.fraction * ProgressBar.STEPS) - self.bar.n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None


def _clock(seconds: float) -> str:
    m, s = divmod(round(seconds), 60)
    h, m = divmod(m, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"
