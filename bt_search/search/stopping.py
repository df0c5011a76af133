"""Stopping a learn run cleanly: on request, on SIGINT/SIGTERM, or at the first failure.

A :class:`StopSwitch` sets the learner's ``stop_requested``; the learner then ends at its
next evaluation boundary with the best tree so far (``stopped == "interrupted"``). Each
signal moves one step: the first stops the search; the next skips the final choice on
validation worlds (:func:`~bt_search.search.summary.summarise_run`), whose answer is then
the search's best, marked as such. ``notify`` tells the user what each step does.
"""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Callable, Iterator, Mapping
from types import FrameType
from typing import Any, Protocol

Notify = Callable[[str, Mapping[str, Any]], None]
"""Called with an event and its details: ``"stop"`` (``signal``; the search stops at the
next evaluation), ``"skip"`` (``signal``; the final choice will be or is being skipped) and
``"final-choice"`` (``candidates``, ``episodes``, ``seconds``: an estimate of its time), sent
by :func:`~bt_search.search.summary.summarise_run` as the final choice starts."""


class Stoppable(Protocol):
    """What a switch acts on: a :class:`~bt_search.search.learner.Learner`."""

    stop_requested: bool


class SkipFinalChoice(BaseException):
    """Raised out of the final choice by a signal asking to skip it (a BaseException, so no
    ``except Exception`` on the way swallows it, as with KeyboardInterrupt)."""


class StopSwitch:
    """Stops the attached learner when asked. ``signal`` is the number of the signal that
    asked (0 if none did); ``failures`` holds every failed evaluation's record seen by
    :meth:`on_evaluation`, which also stops the run at the first one when ``fail_fast``.
    ``skip_final`` says that the final choice is to be skipped (:meth:`skip`)."""

    def __init__(self, fail_fast: bool = False, notify: Notify | None = None):
        self.fail_fast = fail_fast
        self.notify = notify
        self.signal = 0
        self.failures: list[Mapping[str, Any]] = []
        self.skip_final = False
        self._learner: Stoppable | None = None
        self._requested = False
        self._in_final = False

    @property
    def requested(self) -> bool:
        return self._requested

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

    def skip(self) -> None:
        """Skip the final choice: at once when it is running and this is called from a signal
        handler (in the main thread), else when it starts."""
        self.skip_final = True
        if self._in_final:
            raise SkipFinalChoice

    def on_evaluation(self, record: Mapping[str, Any]) -> None:
        """An evaluation record from the learner: keep it if it failed (and stop on it when
        ``fail_fast``)."""
        if record.get("failed"):
            self.failures.append(record)
            if self.fail_fast:
                self.request()

    def announce(self, event: str, **details: Any) -> None:
        if self.notify is not None:
            self.notify(event, details)

    @contextlib.contextmanager
    def final_choice(self, **details: Any) -> Iterator[None]:
        """The block runs the final choice (``details`` go to ``notify``): a signal during it
        raises :class:`SkipFinalChoice` out of it; a skip asked for before raises at once."""
        if self.skip_final:
            raise SkipFinalChoice
        self._in_final = True  # before the announcement: a Ctrl-C typed on seeing it skips
        try:
            self.announce("final-choice", **details)
            yield
        finally:
            self._in_final = False

    def on_signal(self, signum: int) -> None:
        """What SIGINT/SIGTERM do within :meth:`catching_signals`: the first stops the
        search, the next skips the final choice."""
        if not self._requested and not self._in_final:
            self.request(signum)
            self.announce("stop", signal=signum)
            return
        self.signal = self.signal or signum
        if not self.skip_final or self._in_final:
            self.announce("skip", signal=signum)
        self.skip()

    @contextlib.contextmanager
    def catching_signals(self) -> Iterator[StopSwitch]:
        """Within the block, SIGINT and SIGTERM call :meth:`on_signal` instead of ending the
        process (the previous handlers come back after it). Main thread only."""

        def handler(signum: int, frame: FrameType | None) -> None:
            self.on_signal(signum)

        previous = {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield self
        finally:
            for sig, old in previous.items():
                signal.signal(sig, old)
