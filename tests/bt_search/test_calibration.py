"""The calibration figures' arithmetic: precision, and located precision for a task that
counts the things real where its robot believed them."""

from __future__ import annotations

from bt_search.evaluation.calibration import ConditionCalibration, _add


def test_a_pair_gives_precision_only() -> None:
    c = ConditionCalibration("found", 8, 6)
    assert c.precision == 0.75 and c.located_precision is None
    assert c.to_dict() == {"fired": 8, "real": 6, "precision": 0.75}


def test_a_triple_gives_located_precision_too() -> None:
    c = ConditionCalibration("found", 8, 6, 4)
    assert c.to_dict() == {"fired": 8, "real": 6, "precision": 0.75, "located": 4,
                           "located_precision": 0.5}
    assert ConditionCalibration("never", 0, 0, 0).to_dict()["located_precision"] is None


def test_parts_add_up_count_by_count() -> None:
    total: dict[str, list[int]] = {}
    _add(total, "found", (3, 2, 1))
    _add(total, "found", [5, 4, 4])
    _add(total, "likely", (2, 1))
    assert total == {"found": [8, 6, 5], "likely": [2, 1]}
    assert ConditionCalibration("found", *total["found"]).located == 5
