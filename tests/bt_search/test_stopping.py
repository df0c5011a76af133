"""The stop switch's steps (issue 21 item 5): a first signal stops the search, the next
skips the final choice, whenever it comes, also while the final choice is being announced."""

from __future__ import annotations

import signal
from collections.abc import Mapping
from typing import Any

import pytest

from bt_search.search.stopping import SkipFinalChoice, StopSwitch


class Learner:
    stop_requested = False


def test_a_signal_while_the_final_choice_is_announced_skips_it() -> None:
    """The user reads the announcement and types Ctrl-C at once: the block must not run
    (before the fix the signal could land between the announcement and the block, and a
    final choice of minutes ran to its end)."""
    stop = StopSwitch()

    def notify(event: str, details: Mapping[str, Any]) -> None:
        if event == "final-choice":
            stop.on_signal(signal.SIGINT)

    stop.notify = notify
    learner = Learner()
    stop.attach(learner)
    stop.on_signal(signal.SIGINT)
    assert learner.stop_requested and not stop.skip_final
    ran = False
    with pytest.raises(SkipFinalChoice):
        with stop.final_choice(candidates=3, episodes=10, seconds=1.0):
            ran = True
    assert not ran and stop.skip_final


def test_signals_step_from_stop_to_skip() -> None:
    events: list[str] = []
    stop = StopSwitch(notify=lambda event, details: events.append(event))
    stop.on_signal(signal.SIGINT)
    assert stop.requested and not stop.skip_final and events == ["stop"]
    with stop.final_choice(candidates=1, episodes=1, seconds=0.0):
        with pytest.raises(SkipFinalChoice):
            stop.on_signal(signal.SIGINT)
    assert stop.skip_final and events == ["stop", "final-choice", "skip"]
    with pytest.raises(SkipFinalChoice):  # a skip asked for before: at once, unannounced
        with stop.final_choice(candidates=1, episodes=1, seconds=0.0):
            pass
    assert events == ["stop", "final-choice", "skip"]
