"""The switch compiling the simulator's kernels (:mod:`marine_sim.dynamics.kernels`) with numba.

:func:`kernel` decorates a function written in numba-compatible Python (floats, ints, tuples,
float64 arrays): with numba installed it is compiled on first call (``numba.njit``, default
IEEE flags, so ``+ - * / sqrt`` round as in CPython and ``exp``, ``cos``, ``sin``, ``atan2``,
``hypot`` are the same C library calls), its machine code cached on disk next to the source
(``__pycache__``; numba's user-wide cache directory when that is not writable; not cached,
silently, when neither is). Set the environment variable ``MARINE_SIM_JIT=0`` before
importing :mod:`marine_sim` to run the same source uncompiled: the reference the tests hold
the compiled kernels to (:data:`COMPILED` says which is in use). A kernel's array
arguments are made by :func:`data`: uncompiled, they are lists of Python floats, so that the
source computes in Python floats, not numpy scalars.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable
from typing import Any, TypeVar, cast

import numpy as np

__all__ = ["COMPILED", "data", "kernel"]

F = TypeVar("F", bound=Callable[..., Any])

try:
    import numba
except ImportError:  # pragma: no cover - numba is a dependency; the source still runs
    numba = None  # type: ignore[assignment]

COMPILED = numba is not None and os.environ.get("MARINE_SIM_JIT", "1") != "0"
"""Whether :func:`kernel` compiles (numba installed and ``MARINE_SIM_JIT`` is not ``0``)."""


def kernel(f: F) -> F:
    """``f`` compiled by numba (cached on disk) when :data:`COMPILED`, else ``f`` itself."""
    if not COMPILED:
        return f
    try:
        return cast(F, numba.njit(cache=True)(f))
    except RuntimeError:  # no writable cache location: compile in memory only
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return cast(F, numba.njit(f))


def data(a: np.ndarray) -> Any:
    """The kernels' form of the float64 array ``a``: ``a`` itself when :data:`COMPILED`, else
    its (nested) list of Python floats (the kernels index both alike: ``len(a)``,
    ``a[i][j]``)."""
    return a if COMPILED else a.tolist()
