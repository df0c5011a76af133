"""Fixed-seed marine episodes reproduce their recorded results exactly.

For each shipped marine scenario, the manual tree and a few random grammar trees (which
between them use every leaf) run on fixed seeds; each episode's reward, ``info`` figures,
activated nodes and a digest of the final belief (every contact's position, weight,
posterior and flags) must equal the record in ``tests/golden/marine-episodes/`` with ``==``,
floats included. It guards the simulator's speed work: a faster sensor, belief, leaf or
world setup must leave every episode bit for bit as it was. After an intended change of
behaviour, re-record with ``python -m pytest tests/marine_sim/test_episode_fingerprint.py
--record-golden`` and say in the commit what moved and why.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

from bt_search.grammar.core import make_grammar
from bt_search.grammar.rollout import random_tree
from bt_search.runtime.runner import build_runner
from bt_search.scenario.loader import load_scenario
from marine_sim.behaviours import leaf_factory
from marine_sim.episode import play

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "tests" / "golden" / "marine-episodes"
SCENARIOS = ("marine", "marine-classic", "marine-fixed", "marine-harbour", "marine-crosscurrent",
             "marine-mcm")
SEEDS = range(100000, 100008)
RANDOM_TREES = 5


def _fingerprint(scenario: str) -> dict[str, object]:
    sc = load_scenario(ROOT / "scenarios" / f"{scenario}.yaml")
    task = sc.task
    rng = np.random.default_rng(7)
    grammar = make_grammar("structured", sc.groups, sc.default_action)
    trees = [task.manual_tree] + [random_tree(grammar, rng) for _ in range(RANDOM_TREES)]
    out: dict[str, object] = {}
    for t, tree in enumerate(trees):
        for seed in SEEDS:
            world = task.world(seed)
            result = play(world, build_runner(tree, leaf_factory(world), "fast"))
            belief = repr([(c.id, c.x, c.y, c.w, c.p, c.flags, c.done, c.hits, c.seen)
                           for c in world.sensor.contacts])
            out[f"{t}/{seed}"] = {
                "reward": result.reward, "info": result.info,
                "activated": sorted(map(list, result.activated)),
                "belief": hashlib.sha256(belief.encode()).hexdigest()}
    return out


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_fixed_seed_episodes_are_reproduced_exactly(scenario: str,
                                                    request: pytest.FixtureRequest) -> None:
    produced = _fingerprint(scenario)
    golden = GOLDEN / f"{scenario}.json"
    if request.config.getoption("--record-golden"):
        golden.parent.mkdir(parents=True, exist_ok=True)
        golden.write_text(json.dumps(produced, indent=0, sort_keys=True) + "\n")
        return
    recorded = json.loads(golden.read_text())
    differ = [k for k in recorded if produced.get(k) != recorded[k]]
    assert not differ and produced.keys() == recorded.keys(), (
        f"{scenario}: {len(differ)} episodes differ from the record, first "
        f"{differ[:1]}: got {produced.get(differ[0]) if differ else None}, "
        f"recorded {recorded[differ[0]] if differ else None}")
