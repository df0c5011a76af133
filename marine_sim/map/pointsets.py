"""Compiled loops over sets of points (numba kernels, :mod:`marine_sim.dynamics.jit`): the waypoint
nearest a point (:meth:`marine_sim.map.roadmap.Roadmap.nearest`) and the chance that a disc's
earlier looks all missed a point (:meth:`marine_sim.sensing.prior.Prior.undetected`).

Kept apart from the modules that call them, which are compiled by mypyc instead (setup.py): a
numba kernel needs the Python function's bytecode.
"""

from __future__ import annotations

import math
from typing import Any

from marine_sim.dynamics.jit import kernel

__all__ = ["nearest", "undetected"]


@kernel
def nearest(pts: Any, x: float, y: float) -> int:
    """The index of the point of ``pts`` (rows ``x, y``) closest to ``(x, y)``, the lowest
    on a tie: ``argmin`` of the squared distances, each ``dx * dx + dy * dy`` as numpy's
    ``dx ** 2 + dy ** 2`` is."""
    best, best_d2 = 0, math.inf
    for i in range(len(pts)):
        dx, dy = pts[i][0] - x, pts[i][1] - y
        d2 = dx * dx + dy * dy
        if d2 < best_d2:
            best, best_d2 = i, d2
    return best


@kernel
def undetected(lx: Any, ly: Any, lgx: Any, lgy: Any, n: int, cx: float, cy: float, x: float,
                y: float, r2: float, k: float, pmax: float, two: float) -> float:
    """:meth:`marine_sim.sensing.prior.Prior.undetected` of the disc's first ``n`` looks from bucket
    ``(cx, cy)``: the looks of the 3x3 buckets around it, bucket by bucket (column by column),
    each in the order taken (the order of the product). ``two`` is 2.0: a power whose exponent
    is an argument is the C library's ``pow``, as in CPython (a constant 2 compiles to a
    product, which differs from ``pow`` in the last bit now and then)."""
    keep = 1.0
    for gx in (cx - 1.0, cx, cx + 1.0):
        for gy in (cy - 1.0, cy, cy + 1.0):
            for j in range(n):
                if lgx[j] == gx and lgy[j] == gy:
                    d2 = (lx[j] - x) ** two + (ly[j] - y) ** two
                    if d2 <= r2:
                        keep *= 1.0 - pmax * math.exp(-d2 * k)
    return keep
