"""The files a finished learn run leaves beside its log: ``best.json``, ``convergence.png``,
``best.xml`` (BehaviorTree.CPP v4) and ``best-tree.png``."""

from __future__ import annotations

from bt_search.io.run_folder import RunFolder
from bt_search.scenario.loader import Scenario
from bt_search.search.summary import RunResult


def write_run_outputs(folder: RunFolder, sc: Scenario, result: RunResult) -> None:
    """Write ``result`` (``best.json``) and the pictures and export of its tree into
    ``folder``; the convergence plot is drawn from the folder's progress log."""
    from bt_search.io.plots import convergence_png
    from bt_search.tree.btcpp_xml import to_btcpp_xml
    from bt_search.tree.picture import tree_png

    folder.write_best(result.to_dict())
    folder.write_file("convergence.png", convergence_png(
        folder.records(), f"{sc.name}: {sc.learning.method}, seed {sc.seed}",
        result.manual_reward))
    tree = result.tree
    if tree is not None:
        folder.write_file("best.xml", to_btcpp_xml(tree).encode("utf-8"))
        folder.write_file("best-tree.png", tree_png(
            tree, title=f"{sc.name}: best tree ({sc.learning.method}), reward "
            f"{result.reward:.4g} on the training worlds"))
