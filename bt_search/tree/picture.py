"""Pictures of behavior trees in the paper's Fig. 2/3 style, drawn with matplotlib (headless).

A fallback is a box with ``?``, a sequence a box with ``→``, a not-decorator a diamond with
``!``, an action a rectangle with its name and a condition an ellipse with its name. The root
is at the top, children left to right in tick order, edges from parent to child. No Graphviz
binary and no display are needed: everything is drawn on an Agg canvas.

Boxes are sized from their labels (long names wrap at underscores) and packed as a tidy
layout, so the picture grows with the tree and labels never overlap.

With ``counts`` (node path -> how many ticks reached it, e.g. over an episode) each node
shows its count below it and is shaded by frequency; nodes never ticked are light grey with a
dashed outline (the paper's "inactive"). A colour bar at the top explains the shading, and
a key at the bottom the shapes (:mod:`bt_search.tree.picture_key`).

:func:`tree_png` gives PNG bytes, :func:`tree_figure` a Figure sized to the tree, and
:func:`draw_tree` draws into given Axes, returning one :class:`NodeGlyph` per node.
"""

from __future__ import annotations

import io
import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import Colormap, LinearSegmentedColormap, LogNorm, Normalize
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from matplotlib.text import Text

from bt_search.tree.model import Kind, Path, Tree
from bt_search.tree.picture_key import (
    FONT_FAMILY,
    GLYPH,
    KEY_HEIGHT,
    KEY_WIDTH,
    NEVER_EDGE,
    NEVER_FACE,
    NEVER_TEXT,
    draw_colour_key,
    draw_shape_key,
    format_count,
    node_shape,
)

__all__ = ["NodeGlyph", "TreeLayout", "draw_tree", "layout_tree", "tree_figure", "tree_png"]

log = logging.getLogger(__name__)

_PAD_X = 5.0  # points between a label and its box, left/right
_PAD_Y = 3.5  # points between a label and its box, top/bottom
_GAP_X = 12.0  # points between neighbouring boxes of one level
_GAP_Y = 26.0  # points between the lowest footprint of a level and the next level
_COUNT_GAP = 2.0  # points between a box and its count below it
_MARGIN = 8.0  # points around the drawing
_LEGEND_H = 36.0  # points reserved at the top for the colour bar
_MAX_PIXELS = 32000  # Agg's limit on a side is 2**15; stay below it


def figure_png(fig: Figure, dpi: int = 100) -> bytes:
    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def _shade_map() -> Colormap:
    """Light to mid blue-green: black labels stay readable on every shade."""
    from matplotlib import colormaps

    base = colormaps["YlGnBu"]
    return LinearSegmentedColormap.from_list(
        "bt_ticks", [base(0.08 + 0.5 * k / 15) for k in range(16)])


# --- measuring text -----------------------------------------------------------------------
class _Measure:
    """Rendered text extents in points (an Agg renderer at 72 dpi: one pixel, one point)."""

    def __init__(self) -> None:
        self._fig = Figure(dpi=72)
        self._canvas = FigureCanvasAgg(self._fig)
        self._renderer = self._canvas.get_renderer()
        self._cache: dict[tuple[str, float, str], tuple[float, float]] = {}

    def size(self, text: str, fontsize: float, weight: str = "normal") -> tuple[float, float]:
        key = (text, fontsize, weight)
        hit = self._cache.get(key)
        if hit is None:
            t = self._fig.text(0, 0, text, fontsize=fontsize, family=FONT_FAMILY,
                               weight=weight, ha="center", va="center", multialignment="center")
            bb = t.get_window_extent(self._renderer)
            t.remove()
            hit = (float(bb.width), float(bb.height))
            self._cache[key] = hit
        return hit


def wrap_name(name: str, width: int | None) -> str:
    """``name`` on one line, or split into two at the underscore that balances the lines
    best when it is longer than ``width`` characters (the underscore ends the first line)."""
    if width is None or len(name) <= width:
        return name
    cuts = [k + 1 for k, ch in enumerate(name[:-1]) if ch == "_"]
    if not cuts:
        return name
    best = min(cuts, key=lambda k: (max(k, len(name) - k), abs(2 * k - len(name))))
    return name[:best] + "\n" + name[best:]


# --- layout -------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Box:
    path: Path
    node: Tree
    depth: int
    label: str
    width: float  # shape width, points
    height: float  # shape height, points
    count: int | None
    count_size: tuple[float, float]  # width, height of the count text (0, 0 without)

    @property
    def footprint(self) -> float:
        return max(self.width, self.count_size[0])


@dataclass(frozen=True)
class TreeLayout:
    """Where every node goes, in points (y grows upwards; the root's centre is at y=0).

    ``bounds`` is (x0, y0, x1, y1) of the whole drawing including margins, the title and the
    legend strip; ``size`` its width and height in points.
    """

    boxes: Mapping[Path, _Box]
    centers: Mapping[Path, tuple[float, float]]
    bounds: tuple[float, float, float, float]
    fontsize: float
    title: str | None
    legend: bool
    title_height: float
    row_pitch: float

    @property
    def size(self) -> tuple[float, float]:
        x0, y0, x1, y1 = self.bounds
        return x1 - x0, y1 - y0


def _box(measure: _Measure, path: Path, node: Tree, fontsize: float, wrap: int | None,
         counts: Mapping[Path, int] | None) -> _Box:
    kind = node.kind
    if kind in GLYPH:
        label = GLYPH[kind]
        tw, th = measure.size(label, fontsize * 1.25, "bold")
        side = max(tw, th) + 2 * _PAD_Y
        if kind is Kind.NOT:
            side *= 1.35  # a diamond holds its glyph in the middle half
        width = height = side
    else:
        label = wrap_name(node.name, wrap)
        tw, th = measure.size(label, fontsize)
        if kind is Kind.ACTION:
            width, height = tw + 2 * _PAD_X, th + 2 * _PAD_Y
        else:  # an ellipse through the corners of the padded label's rectangle
            a = 1.2 * (tw / 2 + _PAD_X)
            rest = 1.0 - (tw / 2) ** 2 / a**2
            b = (th / 2) / math.sqrt(rest) + 1.5
            width, height = 2 * a, 2 * b
    count = None
    csize = (0.0, 0.0)
    if counts is not None:
        count = int(counts.get(path, 0))
        csize = measure.size(format_count(count), fontsize * 0.8)
    return _Box(path, node, len(path), label, width, height, count, csize)


Contour = list[tuple[float, float]]  # per level below a subtree's root: (left, right) offsets


def _place(path: Path, node: Tree, boxes: Mapping[Path, _Box],
           rel: dict[Path, float]) -> Contour:
    """Lay out the subtree at ``path`` with its root at x=0; fill ``rel`` with each node's x
    offset from its parent (children are packed left to right as tight as their outlines
    allow); return the subtree's outline, one (left, right) per level."""
    half = boxes[path].footprint / 2
    if not node.children:
        return [(-half, half)]
    acc: Contour = []
    xs: list[float] = []
    for i, child in enumerate(node.children):
        cpath = (*path, i)
        contour = _place(cpath, child, boxes, rel)
        if not acc:
            shift = 0.0
        else:
            shift = max(acc[k][1] + _GAP_X - contour[k][0]
                        for k in range(min(len(acc), len(contour))))
            shift = max(shift, xs[-1])
        xs.append(shift)
        for k, (lo, hi) in enumerate(contour):
            if k < len(acc):
                acc[k] = (acc[k][0], shift + hi)
            else:
                acc.append((shift + lo, shift + hi))
    mid = (xs[0] + xs[-1]) / 2
    for i, x in enumerate(xs):
        rel[(*path, i)] = x - mid
    return [(-half, half), *((lo - mid, hi - mid) for lo, hi in acc)]


def layout_tree(tree: Tree, counts: Mapping[Path, int] | None = None, *,
                title: str | None = None, fontsize: float = 10.0, wrap: int | None = 14,
                legend: bool = True) -> TreeLayout:
    """Compute the picture's layout (sizes from rendered text extents) without drawing."""
    measure = _Measure()
    boxes = {path: _box(measure, path, node, fontsize, wrap, counts)
             for path, node in tree.nodes()}
    rel: dict[Path, float] = {}
    _place((), tree, boxes, rel)
    max_h = max(b.height for b in boxes.values())
    count_h = max(b.count_size[1] for b in boxes.values())
    pitch = max_h + (count_h + _COUNT_GAP if counts is not None else 0.0) + _GAP_Y
    centers: dict[Path, tuple[float, float]] = {}
    for path, _node in tree.nodes():  # pre-order: a parent comes before its children
        x = centers[path[:-1]][0] + rel[path] if path else 0.0
        centers[path] = (x, -len(path) * pitch)
    x0 = min(centers[p][0] - b.footprint / 2 for p, b in boxes.items())
    x1 = max(centers[p][0] + b.footprint / 2 for p, b in boxes.items())
    y1 = max_h / 2
    y0 = min(centers[p][1] - _bottom(b) for p, b in boxes.items())
    show_legend = legend and counts is not None
    if legend:  # the shape key, at the bottom
        y0 -= KEY_HEIGHT
        if x1 - x0 < KEY_WIDTH:
            x0, x1 = (x0 + x1 - KEY_WIDTH) / 2, (x0 + x1 + KEY_WIDTH) / 2
    title_h = 0.0
    if title:
        tw, th = measure.size(title, fontsize * 1.2, "bold")
        title_h = th + 6
        x0, x1 = min(x0, -tw / 2), max(x1, tw / 2)
    if show_legend:
        need = 230.0  # colour bar and its "never ticked" swatch
        if x1 - x0 < need:
            x0, x1 = (x0 + x1 - need) / 2, (x0 + x1 + need) / 2
    top = y1 + title_h + (_LEGEND_H if show_legend else 0.0)
    bounds = (x0 - _MARGIN, y0 - _MARGIN, x1 + _MARGIN, top + _MARGIN)
    return TreeLayout(boxes, centers, bounds, fontsize, title, legend, title_h, pitch)


def _bottom(b: _Box) -> float:
    """Distance from a node's centre down to the bottom of its count (or its shape)."""
    extra = b.count_size[1] + _COUNT_GAP if b.count is not None else 0.0
    return b.height / 2 + extra


# --- drawing ------------------------------------------------------------------------------
@dataclass
class NodeGlyph:
    """What was drawn for one node: its shape, its label and (with counts) its count text.
    ``center`` is in the Axes' data coordinates (points at scale 1)."""

    path: Path
    node: Tree
    patch: Patch
    label: Text
    count_text: Text | None = None
    center: tuple[float, float] = (0.0, 0.0)


def _norm(counts: Mapping[Path, int]) -> Normalize:
    ticked = [c for c in counts.values() if c > 0]
    hi = max(ticked, default=1)
    lo = min(ticked, default=1)
    if hi >= 20 * max(lo, 1):
        return LogNorm(vmin=max(lo, 1), vmax=hi)
    return Normalize(vmin=0, vmax=max(hi, 1))


def draw_tree(ax: Axes, tree: Tree, counts: Mapping[Path, int] | None = None, *,
              title: str | None = None, fontsize: float = 10.0, wrap: int | None = 14,
              legend: bool = True, layout: TreeLayout | None = None) -> list[NodeGlyph]:
    """Draw ``tree`` into ``ax`` and return one :class:`NodeGlyph` per node (pre-order).

    Data coordinates are points of the natural-size layout. Fonts and lines are scaled down
    to fit the Axes' current size (never up: a small tree is drawn at its natural size,
    centred); size the Axes before drawing, e.g. from ``layout_tree(...).size``.
    """
    lay = layout or layout_tree(tree, counts, title=title, fontsize=fontsize, wrap=wrap,
                                legend=legend)
    fontsize = lay.fontsize
    x0, y0, x1, y1 = lay.bounds
    width, height = lay.size
    fig = ax.get_figure(root=True)
    assert fig is not None
    bb = ax.get_window_extent()  # display pixels of the Axes as laid out now
    ax_w, ax_h = bb.width * 72 / fig.dpi, bb.height * 72 / fig.dpi
    scale = min(1.0, ax_w / width, ax_h / height)
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    ax.set_xlim(cx - ax_w / scale / 2, cx + ax_w / scale / 2)
    ax.set_ylim(cy - ax_h / scale / 2, cy + ax_h / scale / 2)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_axis_off()

    cmap = _shade_map()
    norm = _norm(counts) if counts is not None else None
    lw = 1.2 * scale
    glyphs: list[NodeGlyph] = []
    for path, node in tree.nodes():
        b = lay.boxes[path]
        x, y = lay.centers[path]
        if path:  # edge from the parent's bottom to this node's top
            px, py = lay.centers[path[:-1]]
            pb = lay.boxes[path[:-1]]
            ax.plot([px, x], [py - _bottom(pb), y + b.height / 2], color="0.25", lw=0.9 * scale,
                    zorder=1, solid_capstyle="butt")
        face: Any = "white"
        edge: Any = "black"
        text_color: Any = "black"
        style = "-"
        if b.count is not None and norm is not None:
            if b.count > 0:
                face = cmap(norm(b.count))
            else:
                face, edge, text_color, style = NEVER_FACE, NEVER_EDGE, NEVER_TEXT, "--"
        patch = node_shape(node.kind, x, y, b.width, b.height)
        patch.set(facecolor=face, edgecolor=edge, linewidth=lw * (1.4 if node.kind.is_composite
                                                                   else 1.0),
                  linestyle=style, zorder=2)
        ax.add_patch(patch)
        is_glyph = node.kind in GLYPH
        label = ax.text(x, y, b.label, ha="center", va="center", multialignment="center",
                        fontsize=(fontsize * 1.25 if is_glyph else fontsize) * scale,
                        weight="bold" if is_glyph else "normal", family=FONT_FAMILY,
                        color=text_color, zorder=3)
        glyph = NodeGlyph(path, node, patch, label, center=(x, y))
        if b.count is not None:
            glyph.count_text = ax.text(x, y - b.height / 2 - _COUNT_GAP, format_count(b.count),
                                       ha="center", va="top", fontsize=fontsize * 0.8 * scale,
                                       family=FONT_FAMILY, color="0.3", zorder=3)
        glyphs.append(glyph)
    top = y1 - _MARGIN
    if lay.title:
        ax.text(cx, top, lay.title, ha="center", va="top", fontsize=fontsize * 1.2 * scale,
                weight="bold", family=FONT_FAMILY)
        top -= lay.title_height
    if lay.legend and norm is not None:
        draw_colour_key(ax, norm, cmap, cx, top, fontsize, scale)
    if lay.legend:
        draw_shape_key(ax, cx, y0 + _MARGIN, fontsize, scale)
    return glyphs


def tree_figure(tree: Tree, counts: Mapping[Path, int] | None = None, *,
                title: str | None = None, fontsize: float = 10.0, wrap: int | None = 14,
                legend: bool = True) -> Figure:
    """A Figure sized to the tree (72 layout points per inch) with one Axes filling it
    (``fig.axes[0]``). To keep the per-node glyphs, or to draw beside other plots, call
    :func:`draw_tree` on an Axes of your own."""
    fig, _ = _figure(tree, counts, title, fontsize, wrap, legend)
    return fig


def _figure(tree: Tree, counts: Mapping[Path, int] | None, title: str | None,
            fontsize: float, wrap: int | None, legend: bool) -> tuple[Figure, list[NodeGlyph]]:
    lay = layout_tree(tree, counts, title=title, fontsize=fontsize, wrap=wrap, legend=legend)
    width, height = lay.size
    fig = Figure(figsize=(width / 72, height / 72))
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, 1))
    glyphs = draw_tree(ax, tree, counts, layout=lay)
    return fig, glyphs


def tree_png(tree: Tree, counts: Mapping[Path, int] | None = None, *, title: str | None = None,
             dpi: int = 100) -> bytes:
    """PNG bytes of the tree picture (see the module docstring). A very large tree is
    rendered at a lower dpi so that no side exceeds what Agg can draw."""
    fig, _ = _figure(tree, counts, title, 10.0, 14, True)
    w, h = fig.get_size_inches()
    limit = _MAX_PIXELS / max(w, h)
    if dpi > limit:
        log.warning("tree of %d nodes is %.0f x %.0f in; rendering at %d dpi instead of %d",
                    tree.size(), w, h, int(limit), dpi)
        dpi = max(1, int(limit))
    return figure_png(fig, dpi=dpi)

