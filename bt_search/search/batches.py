"""The batch loop of the derivation searches: propose, evaluate together, update in order."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TypeVar

from bt_search.evaluation.evaluator import Evaluation
from bt_search.search.types import EvaluateBatch

P = TypeVar("P")


def run_batches(samples: int, batch: int, propose: Callable[[int], Sequence[P]],
                text: Callable[[P], str], evaluate: EvaluateBatch,
                update: Callable[[P, Evaluation], None]) -> int:
    """Spend up to ``samples`` evaluations, at most ``batch`` at a time: ``propose(k)``
    returns up to ``k`` proposals, their ``text``s are evaluated together and ``update``
    takes each proposal with its result, in order. Stops when ``propose`` returns none or
    ``evaluate`` returns fewer results than asked (the budget ran out). Returns how many
    results were taken."""
    done = 0
    while done < samples:
        proposals = propose(min(batch, samples - done))
        if not proposals:
            break
        results = evaluate([text(p) for p in proposals])
        for proposal, ev in zip(proposals, results, strict=False):
            update(proposal, ev)
        done += len(results)
        if len(results) < len(proposals):
            break
    return done
