"""Figures, drawn headless (Agg canvas, no pyplot state, no display needed): one learn run's
convergence, and the comparison of methods over trials (the paper's Fig. 4/5)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from bt_search.search.methods import METHODS
from bt_search.search.settings import VARIANTS
from bt_search.tree.picture import figure_png

DISPLAY_NAMES: dict[str, str] = {
    "mcdags-sa": "MCDAGS+SA",
    "mcdags": "MCDAGS",
    "mcts-sa": "MCTS+SA",
    "no-groups": "No Groups",
    "no-default": "No Default",
    "no-structure": "No Structure",
    "no-restarts": "No Restarts",
    "random": "Random search",
    "random-climb": "Random + climbing",
    "gp": "GP",
    "gp-structured": "GP (structured)",
}
_COLORS = {m: f"C{i}" for i, m in enumerate(METHODS)}  # a method keeps its colour in every plot
VARIANT_SEP = "@"
"""Separates a method from a settings variant in an experiment's row key (``mcdags-sa@paper``;
the variant ``ours`` has no suffix)."""


def row_key(method: str, variant: str = "ours") -> str:
    """The key of ``method`` run in the settings ``variant`` (:data:`VARIANTS`)."""
    return method if variant == "ours" else f"{method}{VARIANT_SEP}{variant}"


def split_row_key(key: str) -> tuple[str, str]:
    """(method, variant) of a row key."""
    method, _, variant = key.partition(VARIANT_SEP)
    return method, variant or "ours"


def display_name(key: str) -> str:
    """A row's name in tables and plots: ``MCDAGS+SA``, ``MCDAGS+SA (paper settings)``."""
    method, variant = split_row_key(key)
    name = DISPLAY_NAMES.get(method, method)
    label = VARIANTS[variant][0] if variant in VARIANTS else variant
    return f"{name} ({label})" if label else name


def _color(key: str) -> str | None:
    return _COLORS.get(split_row_key(key)[0])



def convergence_png(records: Sequence[Mapping[str, Any]], title: str,
                    manual_reward: float | None = None) -> bytes:
    """Best reward against distinct evaluations, one learn run; SA rounds and climbs
    shaded."""
    fig = Figure(figsize=(7, 4), layout="constrained")
    ax = fig.add_subplot()
    xs = [int(r["evaluation"]) for r in records]
    best = [float(r["best_reward"]) for r in records]
    each = [float(r["reward"]) for r in records]
    if xs:
        ax.scatter(xs, each, s=3, alpha=0.25, color="0.5", label="each evaluation", lw=0)
        ax.step(xs, best, where="post", color="C0", lw=2, label="best so far")
        labelled: set[str] = set()
        for phase, (start, end) in phase_spans(records, ("sa", "climb")):
            color, label = _SHADES[phase]
            ax.axvspan(start, end, color=color, alpha=0.08, lw=0,
                       label=None if phase in labelled else label)
            labelled.add(phase)
    if manual_reward is not None:
        ax.axhline(manual_reward, color="C3", ls="--", lw=1.5, label="manual design")
    ax.set_xlabel("distinct evaluations of f(b)")
    ax.set_ylabel("reward f(b) (training seeds)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    return figure_png(fig)


_SHADES = {"sa": ("C2", "SA rounds"), "climb": ("C1", "hill climbing")}


def phase_spans(records: Sequence[Mapping[str, Any]],
                phases: Sequence[str]) -> list[tuple[str, tuple[int, int]]]:
    """The maximal runs of consecutive records in one of ``phases``, as (phase, (first
    evaluation, evaluation after the run or the last one)), in order."""
    out: list[tuple[str, tuple[int, int]]] = []
    current = ""
    start = 0
    for r in records:
        phase = str(r.get("phase", ""))
        if phase != current:
            if current in phases:
                out.append((current, (start, int(r["evaluation"]))))
            current, start = phase, int(r["evaluation"])
    if current in phases and records:
        out.append((current, (start, int(records[-1]["evaluation"]))))
    return out


def resample(xs: np.ndarray, ys: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """A best-so-far step curve (``ys`` at evaluations ``xs``) read at ``grid``: the value of
    the last point at or before each grid point (NaN before the first); a trial that ended
    early keeps its final value."""
    idx = np.searchsorted(xs, grid, side="right") - 1
    out = np.where(idx >= 0, ys[np.clip(idx, 0, None)] if len(ys) else np.nan, np.nan)
    return np.asarray(out, dtype=float)


def identical_curve(drawn: Sequence[tuple[str, np.ndarray]], curve: np.ndarray) -> str | None:
    """The first method in ``drawn`` whose curve equals ``curve`` point for point (NaN where
    both have no trial), else None: a curve drawn over an identical one would hide it."""
    return next((m for m, c in drawn if np.array_equal(c, curve, equal_nan=True)), None)


LEGEND_INSIDE = 10
"""A convergence plot of more curves than this has its legend beside the axes."""


def convergence_comparison_png(curves: Mapping[str, Sequence[tuple[np.ndarray, np.ndarray]]],
                               *, title: str, ylabel: str, manual: bool = False,
                               optimum: float | None = None, points: int = 600) -> bytes:
    """Mean and standard-error band over trials of each method's best-so-far curve, the
    curves resampled on a common grid of distinct evaluations (the paper's Fig. 4/5)."""
    many = len(curves) > LEGEND_INSIDE  # then the legend goes beside the plot, not on it
    fig = Figure(figsize=(12.5, 5.6) if many else (7.5, 4.6), layout="constrained")
    ax = fig.add_subplot()
    ends = [xs[-1] for trials in curves.values() for xs, _ in trials if len(xs)]
    top = int(max(ends, default=1))
    grid = np.unique(np.round(np.linspace(1, top, min(top, points)))).astype(float)
    drawn: list[tuple[str, np.ndarray]] = []  # methods' mean curves so far
    for method, trials in curves.items():
        rows = [resample(xs, ys, grid) for xs, ys in trials if len(xs)]
        if not rows:
            continue
        data = np.vstack(rows)
        n = np.sum(~np.isnan(data), axis=0)
        with np.errstate(invalid="ignore"):
            mean = np.nanmean(np.where(n > 0, data, 0.0), axis=0)
            sem = np.where(n > 1, np.nanstd(data, axis=0, ddof=1) / np.sqrt(np.maximum(n, 1)),
                           0.0) if data.shape[0] > 1 else np.zeros_like(mean)
        color = _color(method)
        count = f"{len(rows)} trial{'' if len(rows) == 1 else 's'}"
        label = f"{display_name(method)} ({count})"
        # a curve identical to one drawn already would hide it: say so, and dash it
        same = identical_curve(drawn, mean)
        if same is not None:
            label += f", same as {display_name(same)}"
        drawn.append((method, mean))
        variant = split_row_key(method)[1] != "ours"
        ax.step(grid, mean, where="post", color=color, lw=1.8, label=label,
                ls=(0, (4, 3)) if same is not None else (0, (1, 1.5)) if variant else "-")
        ax.fill_between(grid, mean - sem, mean + sem, step="post", color=color, alpha=0.2,
                        lw=0)
    if manual:
        ax.axhline(1.0, color="black", ls="--", lw=1.3, label="Manual design")
    if optimum is not None:
        ax.axhline(optimum, color="0.35", ls=":", lw=1.3, label=f"Optimum ({optimum:#.3g})")
    ax.set_xlim(0, top)
    ax.set_xlabel("distinct evaluations of f(b) (trees simulated)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    if many:
        fig.legend(loc="outside right upper", fontsize=8)
    else:
        ax.legend(loc="lower right", fontsize=8, framealpha=0.9)
    return figure_png(fig, dpi=120)


_RELATION_COLORS = {"same": "C2", "generalises": "C0", "specialises": "C9",
                    "same actions": "C1", "part of": "C4", "new": "C3"}


def ablation_png(rows: Sequence[Mapping[str, Any]], title: str) -> bytes:
    """A learned tree's level-1 subtrees, top to bottom in tick order: a bar per subtree of
    the paired reward change without it (± 2 s.e.), coloured by how it stands to the manual
    design (:mod:`bt_search.experiments.ablation`), a diamond at the mean; subtrees never
    ticked (not in b') on a hatched grey band. ``rows``: the ablation's ``SubtreeRow`` dicts."""
    n = len(rows)
    fig = Figure(figsize=(9, 1.3 + 0.7 * max(n, 1)), layout="constrained")
    ax = fig.add_subplot()
    ys = np.arange(n)[::-1]
    labelled: set[str] = set()
    for y, r in zip(ys, rows, strict=True):
        change = float(r["change"])
        change = 0.0 if change != change else change
        if r["ticked"]:
            color, label = _RELATION_COLORS.get(r["relation"], "0.5"), r["relation"]
        else:  # a band across the plot: its (zero) bar would not show
            color, label = "0.6", "never ticked (not in b')"
            ax.axhspan(y - 0.35, y + 0.15, facecolor="0.93", hatch="//", edgecolor="0.75",
                       lw=0, label=label if label not in labelled else None)
            labelled.add(label)
            label = ""
        ax.barh(y - 0.1, change, height=0.45, xerr=2 * float(r["change_sem"]), color=color,
                edgecolor="0.3", capsize=3,
                label=None if not label or label in labelled else label)
        ax.plot([change], [y - 0.1], marker="D", ms=4, color="black", ls="none")
        labelled.add(label)
        text = str(r["subtree"])
        ax.text(0.01, y + 0.33, text if len(text) <= 90 else text[:87] + "...", fontsize=7,
                family="monospace", transform=ax.get_yaxis_transform(), va="center")
    ax.axvline(0.0, color="black", lw=0.8)
    ax.set_yticks(ys, [f"#{int(r['index'])}" for r in rows])
    ax.set_ylim(-0.55, n - 0.35)
    ax.set_xlabel("reward change without the subtree (paired, ± 2 s.e.)")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3, axis="x")
    ax.legend(loc="lower right", fontsize=7, framealpha=0.9)
    return figure_png(fig, dpi=110)


def trials_strip_png(values: Mapping[str, Sequence[float]], *, title: str, ylabel: str,
                     intervals: Mapping[str, tuple[float, float] | None] | None = None,
                     reference: tuple[float, str] | None = None) -> bytes:
    """Per-trial results, one column per method: a point per trial (equal values set side
    by side in a fixed pattern, no random jitter; open for a settings variant's row), the
    mean as a bar and, when given, its interval as an error bar beside it; ``reference`` is
    a (value, label) line."""
    names = list(values)
    fig = Figure(figsize=(max(5.0, 1.5 + 0.9 * len(names)), 4.4), layout="constrained")
    ax = fig.add_subplot()
    labelled = False
    for x, method in enumerate(names):
        ys = np.asarray(values[method], dtype=float)
        color = _color(method) or "C0"
        if not len(ys):
            continue
        mean = float(ys.mean())
        hollow = split_row_key(method)[1] != "ours"  # a settings variant: open circles
        ax.scatter(x + _spread(ys), ys, s=26, facecolor="none" if hollow else color,
                   alpha=0.85, lw=1.2 if hollow else 0.5,
                   edgecolor=color if hollow else "black", zorder=3)
        ax.hlines(mean, x - 0.25, x + 0.25, color="black", lw=1.6, zorder=4,
                  label="_nolegend_" if labelled else "mean")
        ci = (intervals or {}).get(method)
        if ci is not None:
            ax.errorbar([x + 0.32], [mean], yerr=[[mean - ci[0]], [ci[1] - mean]], fmt="none",
                        ecolor="0.3", elinewidth=1.2, capsize=3, zorder=4,
                        label=None if labelled else "95% bootstrap interval")
        labelled = True
    if reference is not None:
        ax.axhline(reference[0], color="0.35", ls="--", lw=1.2, label=reference[1])
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels([display_name(m) for m in names], rotation=30, ha="right",
                       fontsize=8)
    ax.set_xlim(-0.6, len(names) - 0.4)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3, axis="y")
    if labelled or reference is not None:
        ax.legend(loc="best", fontsize=7, framealpha=0.9)
    return figure_png(fig, dpi=120)


def _spread(ys: np.ndarray, step: float = 0.05, width: float = 0.22) -> np.ndarray:
    """Sideways offsets: the k-th point equal to a value goes to a fixed place, alternating
    right and left of the column's centre (0, +step, -step, +2 step, ...)."""
    out = np.zeros(len(ys))
    seen: dict[float, int] = {}
    for i, y in enumerate(ys.tolist()):
        k = seen.get(y, 0)
        seen[y] = k + 1
        out[i] = ((k + 1) // 2) * (1 if k % 2 else -1) * step
    return np.clip(out, -width, width)
