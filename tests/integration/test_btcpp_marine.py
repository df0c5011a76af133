"""The manual marine tree, exported to BehaviorTree.CPP v4 XML and run by the real engine with
its leaves bound to the marine simulator, earns what the py_trees runtime earns."""

from __future__ import annotations

import pathlib

import pytest
import yaml

from bt_search.tree.btcpp_xml import from_btcpp_xml, to_btcpp_xml
from marine_sim.task import make_task

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module",
                params=["marine-classic", "marine-harbour", "marine", "marine-classic+side_scan",
                        "marine+side_scan"])
def task(request):  # type: ignore[no-untyped-def]
    """The default family before drift (marine-classic), the harbour with obstacles the
    vehicle can hit (and drift), the default family navigating by a drifting estimate
    (marine_sim.dynamics.navigation), and each with the side-scan sonar (marine_sim.sensing.sidescan)."""
    name, *models = request.param.split("+")
    with open(ROOT / "scenarios" / f"{name}.yaml", encoding="utf-8") as f:
        params = yaml.safe_load(f)["task_params"]
    if "drift" in models:
        params["navigation"] = {"model": "dead_reckoning"}
    if "side_scan" in models:
        params["sensor"] = {"model": "side_scan"}
    return make_task(params)


def test_manual_tree_through_btcpp_xml_earns_the_py_trees_return(task) -> None:  # type: ignore[no-untyped-def]
    manual = task.manual_tree
    xml = to_btcpp_xml(manual)
    assert from_btcpp_xml(xml) == manual
    for seed in range(100000, 100010):
        ref = task.episode(manual, seed, "py_trees")
        engine = task.episode(manual, seed, "btcpp")
        assert engine.reward == ref.reward, seed
        assert engine.activated == ref.activated, seed
        assert engine.info == ref.info, seed
