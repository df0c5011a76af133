"""Every tree picture carries a key of its node shapes (issue 21 item 8)."""

from __future__ import annotations

from bt_search.tree.model import Kind, parse
from bt_search.tree.picture import layout_tree, tree_figure
from bt_search.tree.picture_key import KEY_HEIGHT, KEY_WIDTH, SHAPE_KEY

TREE = parse("? ( -> ( (0) [0] ) -> ( [1] ) )")


KEY_TEXTS = ["fallback: the first child that does not fail",
             "sequence: until a child does not succeed", "not", "condition", "action"]
"""The key as it must read, written out (not read back from SHAPE_KEY)."""


def test_the_picture_explains_each_shape_and_glyph() -> None:
    fig = tree_figure(TREE)
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert [t for t in texts if t in KEY_TEXTS] == KEY_TEXTS  # each once, in this order
    assert [k for k, _ in SHAPE_KEY] == [Kind.FALLBACK, Kind.SEQUENCE, Kind.NOT,
                                         Kind.CONDITION, Kind.ACTION]


def test_the_key_gets_room_and_can_be_left_out() -> None:
    with_key, without = layout_tree(TREE), layout_tree(TREE, legend=False)
    assert with_key.size[1] == without.size[1] + KEY_HEIGHT
    assert with_key.size[0] >= KEY_WIDTH > without.size[0]
    texts = [t.get_text() for t in tree_figure(TREE, legend=False).axes[0].texts]
    assert "action" not in texts
