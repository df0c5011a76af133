"""How far a learn run is: an estimate from its progress records, and the terminal bar
that shows it (with the messages of a stop: :class:`ProgressBar`).

A run ends at the first of its budgets: ``rounds`` (always), ``max_evaluations`` and
``max_seconds`` (when set). Rounds make fewer distinct evaluations than samples (repeats
are cached), so rounds × samples overstates the evaluations: the rounds' share is counted
as completed rounds plus the current round's evaluations over the mean of the completed
rounds (over ``samples_per_round`` before one completes, capped below a whole round). The
estimate is the largest of the budgets' shares, so it reaches 1 when the run ends by any.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Mapping
from typing import Any


class RunProgress:
    """Feed it every progress record (:meth:`update`) and read the share done, in [0, 1]."""

    def __init__(self, rounds: int, samples_per_round: int, max_evaluations: int | None = None,
                 max_seconds: float | None = None, spent_seconds: float = 0.0):
        self.rounds = rounds
        self.samples_per_round = samples_per_round
        self.max_evaluations = max_evaluations
        self.max_seconds = max_seconds
        self.spent_seconds = spent_seconds
        self.started = time.monotonic()
        self.evaluations = 0
        self.round = 0
        self.done_rounds_evaluations = 0  # evaluations made in completed rounds
        self.in_round = 0
        self.fraction = 0.0

    def update(self, record: Mapping[str, Any]) -> float:
        """Take one evaluation's record (``evaluation``, ``round``); return the share done."""
        rnd = int(record.get("round", self.round) or 0)
        if rnd != self.round:
            self.done_rounds_evaluations += self.in_round
            self.round, self.in_round = rnd, 0
        self.in_round += 1
        self.evaluations = int(record.get("evaluation", self.evaluations + 1))
        done = max(0, self.round - 1)
        per_round = (self.done_rounds_evaluations / done if done and
                     self.done_rounds_evaluations else self.samples_per_round)
        shares = [(done + min(0.99, self.in_round / max(1.0, per_round))) / self.rounds]
        if self.max_evaluations:
            shares.append(self.evaluations / self.max_evaluations)
        if self.max_seconds:
            elapsed = self.spent_seconds + time.monotonic() - self.started
            shares.append(elapsed / self.max_seconds)
        self.fraction = max(self.fraction, min(1.0, max(shares)))
        return self.fraction


class ProgressBar:
    """A tqdm bar over a run (an ``api.ProgressHook``, on stderr), made at the first evaluation: its
    share is the record's ``done`` estimate (rounds and budgets, not rounds × samples)."""

    STEPS = 1000

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.bar: Any = None

    def __call__(self, record: Mapping[str, Any], total: int) -> None:
        if not self.enabled:
            return
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(total=self.STEPS, dynamic_ncols=True, smoothing=0.1,
                            bar_format="{percentage:3.0f}%|{bar}| {desc} "
                            "[{elapsed}<{remaining}]")
        self.bar.set_description_str(
            f"{record['evaluation']} evaluations, round {record['round']}/{record['rounds']} "
            f"{record['phase']}, best {record['best_reward']:.4g}", refresh=False)
        self.bar.update(round(record["done"] * self.STEPS) - self.bar.n)

    def notify(self, event: str, details: Mapping[str, Any]) -> None:
        """A :data:`~bt_search.search.stopping.Notify`: what a Ctrl-C does, the final choice."""
        if event == "final-choice":
            self.close()
            text = (f"final choice: the top {details['candidates']} trees"
                    f"{' and the manual design' if details.get('manual') else ''} on "
                    f"{details['episodes']} validation worlds, about "
                    f"{max(1, round(details['seconds']))} s (Ctrl-C skips it)")
        elif event == "stop":
            text = ("stopping: the evaluations in flight finish, then the best tree so far "
                    "is written (Ctrl-C again skips the final choice on validation worlds)")
        else:
            text = "skipping the final choice: the answer is the search's best"
        if self.bar is not None:
            self.bar.write(text, file=sys.stderr)
        else:
            sys.stderr.write(text + "\n")
            sys.stderr.flush()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None
            self.enabled = False

