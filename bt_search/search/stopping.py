"""Stopping a learn run cleanly: on request, on SIGINT/SIGTERM, or at the first failure.

A :class:`StopSwitch` sets the learner's ``stop_requested``; the learner then ends at its
next evaluation boundary with the best tree so far (``stopped == "interrupted"``).
"""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator, Mapping
from types import FrameType
from typing import Any, Protocol


class Stoppable(Protocol):
    """What a switch acts on: a :class:`~bt_search.search.learner.Learner`."""

    stop_requested: bool


class StopSwitch:
    """Stops the attached learner when asked. ``signal`` is the number of the signal that
    asked (0 if none did); ``failures`` holds every failed evaluation's record seen by
    :meth:`on_evaluation`, which also stops the run at the first one when ``fail_fast``."""

    def __init__(self, fail_fast: bool = False):
        self.fail_fast = fail_fast
        self.signal = 0
        self.failures: list[Mapping[str, Any]] = []
        self._learner: Stoppable | None = None
        self._requested = False

    def attach(self, learner: Stoppable) -> None:
        """Act on ``learner`` from now on (a stop asked for before is passed on)."""
        self._learner = learner
        if self._requested:
            learner.stop_requested = True

    def request(self, signum: int = 0) -> None:
        """Stop at the next evaluation boundary; ``signum`` records the signal that asked."""
        if signum:
            self.signal = signum
        self._requested = True
        if self._learner is not None:
            self._learner.stop_requested = True

    def on_evaluation(self, record: Mapping[str, Any]) -> None:
        """An evaluation record from the learner: keep it if it failed (and stop on it when
        ``fail_fast``)."""
        if record.get("failed"):
            self.failures.append(record)
            if self.fail_fast:
                self.request()

    @contextlib.contextmanager
    def catching_signals(self) -> Iterator[StopSwitch]:
        """Within the block, SIGINT and SIGTERM request a stop instead of ending the process
        (the previous handlers come back after it). Main thread only."""

        def handler(signum: int, frame: FrameType | None) -> None:
            self.request(signum)

        previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield self
        finally:
            for sig, old in previous.items():
                signal.signal(sig, old)
