"""How ``bt-search bench`` measures: repeated, interleaved timings summarised by their median
and range, and the machine they were measured on.

A figure measured once moves with whatever else the machine does. The bench therefore
repeats every timing (:func:`repeats`: 5, 3 with ``--quick``) and reports the median under
the figure's name with its range beside it (``NAME_min``, ``NAME_max``, :func:`spread`). A
ratio of two timings (ours over a baseline) is measured in rounds, each round timing both
sides one after the other, the order reversed every other round (:func:`alternate`), so
that a load that comes and goes falls on both; the ratio is taken per round, then its
median. :func:`machine` says where the figures come from: CPU model, cores, Python and the
versions of the numerical libraries.
"""

from __future__ import annotations

import importlib
import os
import platform
import statistics
from collections.abc import Callable, Mapping, Sequence
from importlib import metadata
from typing import Any

from bt_search import native

__all__ = ["alternate", "machine", "ratios", "repeats", "spread"]

_LIBRARIES = ("bt-search", "numpy", "pymunk", "py_trees")


def repeats(quick: bool) -> int:
    """How many times each timing is repeated."""
    return 3 if quick else 5


def alternate(sides: Mapping[str, Callable[[], float]], rounds: int) -> dict[str, list[float]]:
    """Call every side once per round, in turn, the order reversed every other round (A B,
    B A, A B, ...); each call measures something (seconds, a rate) and returns it. The
    values per side, one per round."""
    names = list(sides)
    out: dict[str, list[float]] = {n: [] for n in names}
    for r in range(rounds):
        for name in names if r % 2 == 0 else names[::-1]:
            out[name].append(sides[name]())
    return out


def ratios(top: Sequence[float], bottom: Sequence[float]) -> list[float]:
    """``top[r] / bottom[r]`` per round."""
    return [a / b for a, b in zip(top, bottom, strict=True)]


def spread(key: str, values: Sequence[float], digits: int,
           scale: float = 1.0) -> dict[str, float]:
    """``key``: the median of ``values`` (times ``scale``), rounded to ``digits``;
    ``key_min`` and ``key_max``: the smallest and largest."""
    vals = [v * scale for v in values]
    return {key: round(statistics.median(vals), digits), f"{key}_min": round(min(vals), digits),
            f"{key}_max": round(max(vals), digits)}


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                name, _, value = line.partition(":")
                if name.strip() in ("model name", "Model", "Hardware"):
                    return value.strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def _version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def machine() -> dict[str, Any]:
    """The machine and software the figures were measured with (plain data)."""
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    out: dict[str, Any] = {
        "cpu": _cpu_model(), "cores": os.cpu_count(), "cores_usable": usable,
        "platform": platform.platform(),
        "python": f"{platform.python_implementation()} {platform.python_version()}"}
    for dist in _LIBRARIES:
        out[dist.replace("-", "_")] = _version(dist)
    out["build"] = native.describe()
    try:  # the physics library's C core, when the installed simulators use pymunk
        out["chipmunk"] = getattr(importlib.import_module("pymunk"), "chipmunk_version", None)
    except ImportError:
        out["chipmunk"] = None
    return out
