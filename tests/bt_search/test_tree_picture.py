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


def rendered(tree: Tree, counts: dict[tuple[int, ...], int] | None = None
             ) -> tuple[Figure, list[NodeGlyph], np.ndarray]:
    """The tree drawn as :func:`tree_png` draws it (no title, 100 dpi), its glyphs, and the
    pixels (RGB in [0, 1], row 0 at the top), checked to be the PNG's own."""
    lay = layout_tree(tree, counts)
    w, h = lay.size
    fig = Figure(figsize=(w / 72, h / 72), dpi=100)
    canvas = FigureCanvasAgg(fig)
    glyphs = draw_tree(fig.add_axes((0, 0, 1, 1)), tree, counts, layout=lay)
    canvas.draw()
    img = np.asarray(canvas.buffer_rgba(), dtype=np.float64)[..., :3] / 255
    png = decode(tree_png(tree, counts))[..., :3]
    assert png.shape == img.shape and np.abs(png - img).max() < 1 / 255
    return fig, glyphs, img


def node_pixels(fig: Figure, g: NodeGlyph, img: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A node's pixels in the picture: inside its shape (3 px in from the outline, its label
    left out), under its outline, and in its label's box."""
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    h, w = img.shape[:2]
    path = g.patch.get_path().transformed(g.patch.get_transform())
    bb = path.get_extents()
    c0, c1 = max(int(bb.x0) - 1, 0), min(int(bb.x1) + 2, w)
    r0, r1 = max(int(h - bb.y1) - 1, 0), min(int(h - bb.y0) + 2, h)
    cols, rows = np.meshgrid(np.arange(c0, c1), np.arange(r0, r1))
    xy = np.column_stack([cols.ravel() + 0.5, h - rows.ravel() - 0.5])
    inside = path.contains_points(xy).reshape(rows.shape)
    core = inside.copy()
    for _ in range(3):  # erode: keep the outline's stroke and its antialiasing out
        e = core.copy()
        e[1:] &= core[:-1]
        e[:-1] &= core[1:]
        e[:, 1:] &= core[:, :-1]
        e[:, :-1] &= core[:, 1:]
        core = e
    lb = g.label.get_window_extent(renderer)
    assert lb.width > 3 and lb.height > 3, f"no label at {g.path}"  # (an unseen one: 1 x 1)
    assert bb.x0 - 1 <= lb.x0 and lb.x1 <= bb.x1 + 1 and bb.y0 - 1 <= lb.y0 and lb.y1 <= bb.y1 + 1
    near = lb.padded(2)
    in_label = ((xy[:, 0] > near.x0) & (xy[:, 0] < near.x1) & (xy[:, 1] > near.y0)
                & (xy[:, 1] < near.y1)).reshape(rows.shape)
    corners = [np.asarray(poly, dtype=np.float64) for poly in path.to_polygons()]
    edge = np.concatenate([np.linspace(poly[:-1], poly[1:], 12, endpoint=False).reshape(-1, 2)
                           for poly in corners])
    er = np.clip((h - edge[:, 1]).astype(int), 0, h - 1)
    ec = np.clip(edge[:, 0].astype(int), 0, w - 1)
    label = img[max(int(h - lb.y1), 0):int(h - lb.y0) + 1, max(int(lb.x0), 0):int(lb.x1) + 1]
    return img[r0:r1, c0:c1][core & ~in_label], img[er, ec], label.reshape(-1, 3)


def check_nodes_drawn(tree: Tree, fig: Figure, glyphs: list[NodeGlyph], img: np.ndarray
                      ) -> list[np.ndarray]:
    """Every node is in the picture: its outline stroked all round (dark, or the dashed
    grey of a never-ticked node), its label inked, and its shape filled with one colour,
    the glyph's face colour. Returns each node's fill colour (pre-order)."""
    assert len(glyphs) == tree.size()
    fills = []
    for g in glyphs:
        inner, outline, label = node_pixels(fig, g, img)
        dashed = g.patch.get_linestyle() == "--"
        assert np.mean(outline.max(axis=1) < 0.7) > (0.4 if dashed else 0.9), g.path
        assert len(inner) >= 10, g.path
        fill = np.median(inner, axis=0)
        assert np.abs(inner - fill).max() < 0.02, f"{g.path} is not filled with one colour"
        text = np.abs(label - fill).max(axis=1) > 0.3  # dark text on the fill
        assert np.mean(text) > 0.05, f"no label drawn at {g.path}"
        assert np.allclose(fill, g.patch.get_facecolor()[:3], atol=0.01), g.path
        fills.append(fill)
    return fills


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


def test_png_with_counts_shows_every_node_in_its_own_shade() -> None:
    """Counts all different (the root's 0): the PNG shows the never-ticked root light grey,
    and every other node, of every kind, filled with a colour of the shading, a different
    one for each count and darker the more ticks."""
    counts = {p: k * 7 for k, (p, _) in enumerate(MANUAL.nodes())}
    fig, glyphs, img = rendered(MANUAL, counts)
    fills = check_nodes_drawn(MANUAL, fig, glyphs, img)
    assert {g.node.kind for g in glyphs} == set(Kind)
    assert np.allclose(fills[0], (0.9, 0.9, 0.9), atol=0.01)  # the root: never ticked
    ticked = sorted(zip((counts[g.path] for g in glyphs[1:]), fills[1:], strict=True),
                    key=lambda cf: cf[0])
    for _, fill in ticked:
        assert fill.max() - fill.min() > 0.15  # a colour, not a grey
    lum = [float(fill.mean()) for _, fill in ticked]
    assert all(a > b for a, b in itertools.pairwise(lum))  # more ticks, darker
    distinct = {tuple(np.round(fill * 255).astype(int)) for _, fill in ticked}
    assert len(distinct) == len(ticked) == MANUAL.size() - 1


@pytest.mark.parametrize("text", ["[coverage]", "(target_found)", "! ( (is_armed) )",
                                  "-> ( [a] )"])
def test_tiny_trees(text: str) -> None:
    tree = parse(text)
    fig, glyphs = drawn(tree)
    check_glyphs(tree, fig, glyphs)
    fills = check_nodes_drawn(tree, *rendered(tree))
    assert all(np.allclose(f, 1.0) for f in fills)  # without counts: white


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
