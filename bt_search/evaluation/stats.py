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


def ratio(value: float | None, reference: float | None) -> float | None:
    """``value / reference`` (a reward normalised by a reference's), or None when either is
    missing or the reference is 0."""
    if value is None or not reference:
        return None
    return value / reference
