"""Racing: an evaluation that stops early once its tree is clearly worse than the best.

Most trees a search evaluates score far below the best so far (on the MCM learn's 2,000
evaluations about half are below it by more than two standard errors after 3 of their 8
episodes; docs/results/mcm/README.md). With ``learning.race_episodes: k`` an evaluation the
learner asks for while it has a best tree on the current training worlds plays the first
``k`` of its episodes and stops there when

    mean(first k) + race_sigmas * s.e.(first k) < the best tree's f(b),

the s.e. the sample standard deviation over sqrt(k) (:func:`~bt_search.evaluation.stats.
standard_error`). Its f(b) is then the mean of those ``k`` episodes (an unbiased estimate on
fewer worlds, below the best by construction, so it never becomes the incumbent); the
progress log marks it ``raced``. The threshold is the best at the moment the batch is asked
for, so the result depends on the batch, never on the workers. Re-scoring on new worlds,
the improvement reference, the manual design's and the final choice's evaluations never
race. Off (0) by default: the paper's f(b) plays every episode.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from bt_search.evaluation.stats import standard_error

Race = tuple[int, float, float]
"""``(after, sigmas, below)``: stop after ``after`` episodes when the mean plus ``sigmas``
standard errors is below ``below`` (plain data: it travels to the workers)."""


def stops(race: Race | None, rewards: Sequence[float]) -> bool:
    """Whether an evaluation with ``rewards`` so far stops here under ``race``."""
    if race is None:
        return False
    after, sigmas, below = race
    if len(rewards) != after or not math.isfinite(below):
        return False
    return sum(rewards) / after + sigmas * standard_error(rewards) < below
