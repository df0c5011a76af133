"""The statistics every report shares: the standard error of a mean and a guarded ratio."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def standard_error(values: Sequence[float] | np.ndarray) -> float:
    """The standard error of the mean of ``values``: sample standard deviation (ddof 1) over
    the square root of their count; 0.0 for fewer than two values."""
    arr = np.asarray(values, dtype=float)
    if len(arr) < 2:
        return 0.0
    return float(arr.std(ddof=1) / math.sqrt(len(arr)))


def ratio(value: float | None, reference: float | None, floor: float = 0.0) -> float | None:
    """A reward normalised by a reference's: the share of the way from ``floor`` to the
    reference that ``value`` goes, ``(value - floor) / (reference - floor)`` (1: as good as
    the reference; 0: as good as the floor), defined for rewards of any sign. With the
    default floor 0 it is ``value / reference`` (the paper's normalisation, whose rewards
    are counts). None when either is missing or the reference is the floor. The floor of
    a task with costs is its do-nothing tree's reward (:func:`bt_search.evaluation.
    evaluator.held_out_floor`): a -742 pick-and-place tree then reads -0.01, not 47.86."""
    if value is None or reference is None or reference == floor:
        return None
    return (value - floor) / (reference - floor)
