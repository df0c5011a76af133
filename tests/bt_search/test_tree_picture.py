"""Tree pictures (paper Fig. 2/3 style): one glyph per node, no overlaps, sizes, counts."""

from __future__ import annotations

import io
import itertools

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.image import imread
from matplotlib.patches import Ellipse, Polygon, Rectangle
from matplotlib.transforms import Bbox

from bt_search.tree.model import Kind, Tree, action, condition, fallback, not_, parse, sequence
from bt_search.tree.picture import (
    NodeGlyph,
    draw_tree,
    format_count,
    layout_tree,
    tree_figure,
    tree_png,
    wrap_name,
)
from tests.conftest import MANUAL_TREE_TEXT, MARINE_GROUPS

MANUAL = parse(MANUAL_TREE_TEXT)
ACTIONS = [a for g in MARINE_GROUPS for a in g.actions]
CONDITIONS = [c for g in MARINE_GROUPS for c in g.conditions]


def random_tree(rng: np.random.Generator, at_least: int, max_depth: int = 5) -> Tree:
    """A random tree of the marine names with at least ``at_least`` nodes."""

    def leaf() -> Tree:
        r = rng.random()
        if r < 0.45:
            return action(str(rng.choice(ACTIONS)))
        if r < 0.85:
            return condition(str(rng.choice(CONDITIONS)))
        return not_(condition(str(rng.choice(CONDITIONS))))

    def build(budget: int, depth: int) -> Tree:
        n = min(int(rng.integers(2, 5)), budget - 1)
        if n < 1 or depth >= max_depth or budget < 4:
            return leaf()
        cuts = np.sort(rng.choice(np.arange(1, budget - 1), size=n - 1, replace=False))
        parts = np.diff(np.concatenate([[0], cuts, [budget - 1]]))
        kids = [build(int(b), depth + 1) for b in parts]
        return (fallback if rng.random() < 0.5 else sequence)(*kids)

    budget = at_least + 8
    while True:
        tree = build(budget, 0)
        if tree.size() >= at_least:
            return tree
        budget += 1 + at_least // 10


BIG = random_tree(np.random.default_rng(5), 60)


def decode(png: bytes) -> np.ndarray:
    img = imread(io.BytesIO(png), format="png")
    assert img.ndim == 3 and img.shape[2] in (3, 4)
    return np.asarray(img)


def ink(img: np.ndarray) -> float:
    """Fraction of pixels that are not (near) white."""
    return float(np.mean(img[..., :3].min(axis=2) < 0.9))


def drawn(tree: Tree, counts: dict[tuple[int, ...], int] | None = None
          ) -> tuple[Figure, list[NodeGlyph]]:
    """The tree drawn at its natural size, the way tree_figure does, keeping the glyphs."""
    lay = layout_tree(tree, counts, title="t")
    w, h = lay.size
    fig = Figure(figsize=(w / 72, h / 72))
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0, 0, 1, 1))
    return fig, draw_tree(ax, tree, counts, layout=lay)


def extents(fig: Figure, glyphs: list[NodeGlyph]) -> list[tuple[str, Bbox]]:
    """Every label, count and shape drawn, as display-space boxes."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    out = []
    for g in glyphs:
        out.append((f"label {g.path}", g.label.get_window_extent(renderer)))
        out.append((f"shape {g.path}", g.patch.get_window_extent(renderer)))
        if g.count_text is not None:
            out.append((f"count {g.path}", g.count_text.get_window_extent(renderer)))
    return out


def overlaps(a: Bbox, b: Bbox, tol: float = 0.5) -> bool:
    return (min(a.x1, b.x1) - max(a.x0, b.x0) > tol) and (min(a.y1, b.y1) - max(a.y0, b.y0) > tol)


def check_glyphs(tree: Tree, fig: Figure, glyphs: list[NodeGlyph]) -> None:
    # one glyph per node, with the node's path and the right shape
    assert len(glyphs) == tree.size()
    assert [g.path for g in glyphs] == [p for p, _ in tree.nodes()]
    shapes = {Kind.FALLBACK: Rectangle, Kind.SEQUENCE: Rectangle, Kind.ACTION: Rectangle,
              Kind.CONDITION: Ellipse, Kind.NOT: Polygon}
    for g in glyphs:
        assert g.node == tree.at(g.path)
        assert isinstance(g.patch, shapes[g.node.kind]), g.path
        text = g.label.get_text()
        if g.node.kind.is_leaf:
            assert text.replace("\n", "") == g.node.name
        else:
            assert text == {Kind.FALLBACK: "?", Kind.SEQUENCE: "→", Kind.NOT: "!"}[g.node.kind]
    boxes = extents(fig, glyphs)
    labels = [(n, b) for n, b in boxes if not n.startswith("shape")]
    for (na, a), (nb, b) in itertools.combinations(labels, 2):
        assert not overlaps(a, b), f"{na} overlaps {nb}"
    shapes_bb = {n[6:]: b for n, b in boxes if n.startswith("shape")}
    for (na, a), (nb, b) in itertools.combinations(shapes_bb.items(), 2):
        assert not overlaps(a, b), f"shape {na} overlaps shape {nb}"
    # every label sits inside its own shape's box, and overlaps no other shape
    for name, bb in labels:
        kind, path = name.split(" ", 1)
        own = shapes_bb[path]
        if kind == "label":
            assert own.x0 - 1 <= bb.x0 and bb.x1 <= own.x1 + 1, f"{name} sticks out of its box"
            assert own.y0 - 1 <= bb.y0 and bb.y1 <= own.y1 + 1, f"{name} sticks out of its box"
        for other, sb in shapes_bb.items():
            if other != path:
                assert not overlaps(bb, sb), f"{name} overlaps shape {other}"


@pytest.mark.parametrize("tree", [MANUAL, BIG], ids=["manual", "random60"])
def test_one_glyph_per_node_and_no_overlaps(tree: Tree) -> None:
    assert tree.size() >= (25 if tree is MANUAL else 60)
    fig, glyphs = drawn(tree)
    check_glyphs(tree, fig, glyphs)


@pytest.mark.parametrize("tree", [MANUAL, BIG], ids=["manual", "random60"])
def test_counts_no_overlaps_and_shading(tree: Tree) -> None:
    rng = np.random.default_rng(1)
    counts = {p: (0 if rng.random() < 0.3 else int(rng.integers(1, 20000)))
              for p, _ in tree.nodes()}
    fig, glyphs = drawn(tree, counts)
    check_glyphs(tree, fig, glyphs)
    for g in glyphs:
        assert g.count_text is not None
        assert g.count_text.get_text() == format_count(counts[g.path])
        face = g.patch.get_facecolor()[:3]
        if counts[g.path] == 0:
            assert np.allclose(face, (0.9, 0.9, 0.9)), g.path  # never ticked: light grey
        else:
            assert not np.allclose(face, (0.9, 0.9, 0.9)) and face != (1.0, 1.0, 1.0)
    assert len(fig.axes[0].child_axes) == 1  # the colour bar


def test_shading_orders_by_frequency() -> None:
    tree = parse("? ( -> ( (a) [b] ) -> ( [c] ) )")
    counts = {(): 100, (0,): 100, (0, 0): 100, (0, 1): 10, (1,): 90, (1, 0): 1}
    _, glyphs = drawn(tree, counts)
    lum = {g.path: float(np.mean(np.asarray(g.patch.get_facecolor(), dtype=float)[:3]))
           for g in glyphs}
    assert lum[(0, 0)] < lum[(0, 1)] < lum[(1, 0)]  # more ticks, darker


def test_png_decodes_is_not_blank_and_grows_with_the_tree() -> None:
    small = parse("? ( -> ( (mine_found) [disarm] ) -> ( [coverage] ) )")
    imgs = [decode(tree_png(t)) for t in (small, MANUAL, BIG)]
    for img in imgs:
        assert img.shape[0] >= 100 and img.shape[1] >= 150
        assert 0.005 < ink(img) < 0.5
    widths = [img.shape[1] for img in imgs]
    assert widths[0] < widths[1] < widths[2]
    assert imgs[0].shape[0] < imgs[1].shape[0]  # deeper tree, taller picture


def test_png_dpi_and_title() -> None:
    a = decode(tree_png(MANUAL, dpi=50))
    b = decode(tree_png(MANUAL, dpi=100, title="Manual design"))
    assert b.shape[1] == pytest.approx(2 * a.shape[1], rel=0.05)
    assert b.shape[0] > 2 * a.shape[0] - 4  # the title adds height


def test_png_with_counts_has_colour() -> None:
    counts = {p: k * 7 for k, (p, _) in enumerate(MANUAL.nodes())}
    img = decode(tree_png(MANUAL, counts))
    rgb = img[..., :3]
    colourful = np.mean(rgb.max(axis=2) - rgb.min(axis=2) > 0.15)
    assert colourful > 0.01


@pytest.mark.parametrize("text", ["[coverage]", "(target_found)", "! ( (is_armed) )",
                                  "-> ( [a] )"])
def test_tiny_trees(text: str) -> None:
    tree = parse(text)
    fig, glyphs = drawn(tree)
    check_glyphs(tree, fig, glyphs)
    assert ink(decode(tree_png(tree))) > 0.001


def test_large_tree_renders() -> None:
    tree = random_tree(np.random.default_rng(9), 150, max_depth=7)
    _, glyphs = drawn(tree)
    assert len(glyphs) == tree.size() >= 150
    img = decode(tree_png(tree))
    assert img.shape[1] > decode(tree_png(BIG)).shape[1]


def test_very_wide_tree_stays_within_agg_limits() -> None:
    tree = fallback(*(action(f"action_{k}") for k in range(400)))
    img = decode(tree_png(tree, dpi=200))  # about 48000 px wide at 200 dpi: capped
    assert 30000 < img.shape[1] <= 32000


def test_draw_into_a_smaller_axes_scales_down_without_overlaps() -> None:
    fig = Figure(figsize=(10, 4))
    FigureCanvasAgg(fig)
    fig.add_axes((0.03, 0.1, 0.3, 0.8)).plot([0, 1], [0, 1])  # e.g. the episode's map
    ax = fig.add_axes((0.36, 0.0, 0.64, 1.0))
    counts = {p: 5 for p, _ in MANUAL.nodes()}
    glyphs = draw_tree(ax, MANUAL, counts)
    assert float(glyphs[0].label.get_fontsize()) < 12.5  # the 12.5 pt glyph font was scaled down
    check_glyphs(MANUAL, fig, glyphs)


def test_tree_figure_is_sized_to_the_tree() -> None:
    fig = tree_figure(MANUAL, title="x")
    w, h = fig.get_size_inches()
    lay = layout_tree(MANUAL, title="x")
    assert (w * 72, h * 72) == pytest.approx(lay.size)
    assert len(fig.axes) == 1


def test_wrap_name() -> None:
    assert wrap_name("disarm", 14) == "disarm"
    assert wrap_name("take_to_drop_off", 14) == "take_to_\ndrop_off"
    assert wrap_name("go_to_likely_target", 14).replace("\n", "") == "go_to_likely_target"
    assert wrap_name("averyveryverylongname", 14) == "averyveryverylongname"
    assert wrap_name("take_to_drop_off", None) == "take_to_drop_off"


def test_format_count() -> None:
    assert [format_count(n) for n in (0, 7, 9999, 12345, 999_999, 4_500_000)] == [
        "0", "7", "9999", "12.3k", "1000k", "4.5M"]
