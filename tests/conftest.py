"""Shared fixtures: the paper's marine groups, the multiplication task."""

from __future__ import annotations

import pytest

from bt_search.base import Group

MARINE_GROUPS = (
    Group("comms", ("go_to_comms", "report"), ("in_comms", "target_found", "at_surface")),
    Group("mines", ("disarm",), ("mine_found", "is_armed")),
    Group("objects", ("pick_up", "take_to_drop_off"), ("object_found", "carrying_object")),
    Group("likely", ("go_to_likely_target",), ("likely_target_found",)),
    Group("random_walk", ("random_walk",)),
    Group("shortest_path", ("shortest_path",)),
    Group("coverage", ("coverage",)),
)
MANUAL_TREE_TEXT = (
    "? ( -> ( (target_found) ? ( (in_comms) [go_to_comms] ) [report] ) -> ( (mine_found) "
    "? ( ! ( (is_armed) ) [disarm] ) ) -> ( ? ( ! ( (carrying_object) ) [take_to_drop_off] ) "
    "(object_found) [pick_up] ) -> ( (likely_target_found) [go_to_likely_target] ) "
    "-> ( [coverage] ) )"
)


@pytest.fixture
def marine_groups() -> tuple[Group, ...]:
    return MARINE_GROUPS
