"""Figures, drawn headless (Agg canvas, no pyplot state, no display needed)."""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def figure_png(fig: Figure, dpi: int = 100) -> bytes:
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def convergence_png(records: Sequence[Mapping[str, Any]], title: str,
                    manual_reward: float | None = None) -> bytes:
    """Best reward against distinct evaluations, one learn run; SA rounds shaded."""
    fig = Figure(figsize=(7, 4), layout="constrained")
    ax = fig.add_subplot()
    xs = [int(r["evaluation"]) for r in records]
    best = [float(r["best_reward"]) for r in records]
    each = [float(r["reward"]) for r in records]
    if xs:
        ax.scatter(xs, each, s=3, alpha=0.25, color="0.5", label="each evaluation", lw=0)
        ax.step(xs, best, where="post", color="C0", lw=2, label="best so far")
        start = None
        for r in records:
            if r.get("phase") == "sa" and start is None:
                start = r["evaluation"]
            elif r.get("phase") != "sa" and start is not None:
                ax.axvspan(start, r["evaluation"], color="C2", alpha=0.08, lw=0)
                start = None
        if start is not None:
            ax.axvspan(start, xs[-1], color="C2", alpha=0.08, lw=0, label="SA rounds")
    if manual_reward is not None:
        ax.axhline(manual_reward, color="C3", ls="--", lw=1.5, label="manual design")
    ax.set_xlabel("distinct evaluations of f(b)")
    ax.set_ylabel("reward f(b) (training seeds)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    return figure_png(fig)
