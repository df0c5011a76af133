"""The keys of a tree picture (:mod:`bt_search.tree.picture`): what each node shape means
(:func:`draw_shape_key`, at the bottom of every picture with ``legend``) and, with tick
counts, the colour bar of the shading and the "never ticked" swatch
(:func:`draw_colour_key`, at the top). Also the node shapes and styles both share."""

from __future__ import annotations

import math

from matplotlib.axes import Axes
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Colormap, LogNorm, Normalize
from matplotlib.patches import Ellipse, Patch, Polygon, Rectangle

from bt_search.tree.model import Kind

GLYPH = {Kind.FALLBACK: "?", Kind.SEQUENCE: "→", Kind.NOT: "!"}
FONT_FAMILY = "DejaVu Sans"
NEVER_FACE = "0.9"
NEVER_EDGE = "0.6"
NEVER_TEXT = "0.45"
SHAPE_KEY = ((Kind.FALLBACK, "fallback: the first child that does not fail"),
             (Kind.SEQUENCE, "sequence: until a child does not succeed"),
             (Kind.NOT, "not"), (Kind.CONDITION, "condition"), (Kind.ACTION, "action"))
_SWATCH = (22.0, 12.0)
_CHAR = 0.33  # a key character's width, in points per point of the base font size
_GAP = 12.0
KEY_HEIGHT = 24.0
"""Points the shape key takes at the bottom of a picture."""
KEY_WIDTH = sum(_SWATCH[0] + 4 + len(m) * _CHAR * 10.0 + _GAP for _, m in SHAPE_KEY)
"""Points the shape key needs across at the default font size (a narrower picture is
widened to it)."""


def format_count(n: int) -> str:
    """A tick count in at most five characters: ``7``, ``1234``, ``12.3k``, ``4.5M``."""
    if n < 10_000:
        return str(n)
    for div, unit in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if n >= div:
            v = n / div
            return f"{v:.1f}{unit}" if v < 100 else f"{v:.0f}{unit}"
    return str(n)  # pragma: no cover - unreachable for n >= 10_000



def node_shape(kind: Kind, x: float, y: float, w: float, h: float) -> Patch:
    """The shape of a node of ``kind`` centred at (x, y): an ellipse for a condition, a
    diamond for a not-decorator, a rectangle otherwise."""
    if kind is Kind.CONDITION:
        return Ellipse((x, y), w, h)
    if kind is Kind.NOT:
        return Polygon([(x, y + h / 2), (x + w / 2, y), (x, y - h / 2), (x - w / 2, y)],
                       closed=True)
    return Rectangle((x - w / 2, y - h / 2), w, h)


def draw_shape_key(ax: Axes, cx: float, bottom: float, fontsize: float, scale: float) -> None:
    """One row, centred on ``cx`` just above ``bottom``: each node shape with its glyph and
    what it means."""
    small = fontsize * 0.75 * scale
    sw, sh = _SWATCH[0] * scale, _SWATCH[1] * scale
    y = bottom + KEY_HEIGHT / 2
    x = cx - KEY_WIDTH * fontsize / 10.0 * scale / 2
    for kind, meaning in SHAPE_KEY:
        patch = node_shape(kind, x + sw / 2, y, sw, sh)
        patch.set(facecolor="white", edgecolor="black",
                  linewidth=(1.2 if kind.is_composite else 0.8) * scale)
        ax.add_patch(patch)
        if kind in GLYPH:
            ax.text(x + sw / 2, y, GLYPH[kind], ha="center", va="center", fontsize=small,
                    weight="bold", family=FONT_FAMILY)
        ax.text(x + sw + 4 * scale, y, meaning, ha="left", va="center", fontsize=small,
                family=FONT_FAMILY, color="0.2")
        x += (sw + 4 + len(meaning) * _CHAR * fontsize + _GAP) * scale


def draw_colour_key(ax: Axes, norm: Normalize, cmap: Colormap, cx: float, top: float,
            fontsize: float, scale: float) -> None:
    """A horizontal colour bar (ticks reached) and a grey 'never ticked' swatch."""
    small = fontsize * 0.75 * scale
    bar_w, bar_h = 120.0, 7.0
    bar_x = cx - 20
    bar_y = top - 10 - bar_h
    cax = ax.inset_axes((bar_x, bar_y, bar_w, bar_h), transform=ax.transData)
    fig = ax.get_figure()
    assert fig is not None
    cb = fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), cax=cax, orientation="horizontal")
    cb.ax.minorticks_off()
    lo, hi = float(norm.vmin or 0), float(norm.vmax or 1)
    mid = math.sqrt(lo * hi) if isinstance(norm, LogNorm) else (lo + hi) / 2
    ticks = sorted({round(lo), round(mid), round(hi)})
    cb.set_ticks(ticks, labels=[format_count(int(t)) for t in ticks])
    cb.ax.tick_params(labelsize=small, length=2 * scale, width=0.6 * scale, pad=1)
    cb.outline.set_linewidth(0.6 * scale)
    cb.ax.set_title("ticks reached" + (" (log scale)" if isinstance(norm, LogNorm) else ""),
                    fontsize=small, pad=2 * scale)
    sw_x = cx - 115
    ax.add_patch(Rectangle((sw_x, bar_y - 1), 12, bar_h + 2, facecolor=NEVER_FACE,
                           edgecolor=NEVER_EDGE, linestyle="--", linewidth=0.8 * scale))
    ax.text(sw_x + 16, bar_y + bar_h / 2, "never ticked", ha="left", va="center",
            fontsize=small, family=FONT_FAMILY, color=NEVER_TEXT)
