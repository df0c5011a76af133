"""Fixed-seed runs reproduce their recorded ``progress.jsonl`` and ``best.json`` byte for byte.

The records in ``tests/golden/`` were made by the code these tests guard; a refactor that
changes a single evaluation, draw or summary field fails here. After an intended change of
behaviour, re-record with ``python -m pytest tests/test_behaviour_unchanged.py --record-golden``
and say in the commit what moved and why.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from bt_search.cli import main

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = Path(__file__).with_name("golden")
FILES = ("progress.jsonl", "best.json")

MULTIPLICATION_METHODS = ("mcdags-sa", "mcdags", "mcts-sa", "no-groups", "no-default",
                          "no-structure", "no-restarts", "random")
SMALL_MARINE = """\
name: marine-small
task: marine
seed: 3
task_params: {duration_s: 240, integrator: stepped}
learning: {method: mcdags-sa, rounds: 12, samples_per_round: 6, episodes_per_evaluation: 2,
           sa_iterations: 8, rotate_worlds: 0, climb_literals: 0,
           validation_episodes: 3, validation_candidates: 3, initial_mcdags_rounds: 10}
"""
# initial_mcdags_rounds: the marine task's default when the records were made (it is 3 now);
# the records guard the code's behaviour, not the task's defaults
ROTATING_MARINE = SMALL_MARINE.replace("rotate_worlds: 0, climb_literals: 0",
                                       "rotate_worlds: 1, climb_literals: 2, "
                                       "climb_evaluations: 6")

NO_CLIMB = (ROOT / "scenarios" / "multiplication.yaml").read_text().replace(
    "climb_literals: 2", "climb_literals: 0")

CASES = [
    ("multiplication-scenario", (ROOT / "scenarios" / "multiplication.yaml").read_text(),
     ["--samples-per-round", "100", "--max-evaluations", "700"]),
    ("multiplication-random-climb", (ROOT / "scenarios" / "multiplication.yaml").read_text(),
     ["--method", "random-climb", "--samples-per-round", "100", "--max-evaluations", "500"]),
    *[(f"multiplication-{m}", NO_CLIMB,
       ["--method", m, "--rounds", "14", "--samples-per-round", "20",
        "--max-evaluations", "400"]) for m in MULTIPLICATION_METHODS],
    ("marine-small", SMALL_MARINE, ["--max-evaluations", "90"]),
    ("marine-small-exact", SMALL_MARINE.replace(", integrator: stepped", ""),
     ["--max-evaluations", "90"]),
    ("marine-small-rotating", ROTATING_MARINE.replace(", integrator: stepped", ""),
     ["--max-evaluations", "120"]),
]


@pytest.mark.parametrize(("name", "text", "flags"), CASES, ids=[c[0] for c in CASES])
def test_fixed_seed_runs_are_reproduced_byte_for_byte(
        name: str, text: str, flags: list[str], tmp_path: Path,
        request: pytest.FixtureRequest) -> None:
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(text)
    out = tmp_path / "run"
    assert main(["learn", str(scenario), *flags, "--out", str(out), "--quiet",
                 "--executor", "serial"]) == 0
    record = request.config.getoption("--record-golden")
    for file in FILES:
        golden = GOLDEN / name / file
        produced = (out / file).read_bytes()
        if record:
            golden.parent.mkdir(parents=True, exist_ok=True)
            golden.write_bytes(produced)
            continue
        expected = golden.read_bytes()
        if produced != expected:
            got, want = produced.decode().splitlines(), expected.decode().splitlines()
            first = next((i for i, (a, b) in enumerate(zip(got, want, strict=False)) if a != b),
                         min(len(got), len(want)))
            pytest.fail(f"{name}/{file} differs from the record at line {first + 1}: "
                        f"got {got[first] if first < len(got) else '<end>'!r}, "
                        f"recorded {want[first] if first < len(want) else '<end>'!r}")
