"""Claims (``experiment --claims``): each judged holds / holds in direction only / does not
hold on the experiment's own statistics; bad files refused before anything is written."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from bt_search.errors import ScenarioError
from bt_search.experiments.claims import DIRECTION, FAILS, HOLDS, UNTESTED, read_claims, verdicts
from bt_search.experiments.experiment import run_experiment

ROOT = Path(__file__).resolve().parents[2]
FIG5 = ROOT / "docs" / "results" / "fig5-marine-10k"
METHODS = "mcdags-sa,mcdags,random"


def _stats(means: dict[str, float | None], tests: dict[str, tuple[float | None, bool]],
           ci: tuple[float, float] = (0.9, 1.1)) -> dict[str, Any]:
    return {"methods": {m: {"mean": v, "ci_low": ci[0], "ci_high": ci[1], "values": [v] * 3}
                        for m, v in means.items()},
            "comparisons": [{"method": m, "reference": "a", "p_holm": p, "significant": s}
                            for m, (p, s) in tests.items()],
            "label": "held-out normalized reward"}


def test_a_better_claim_holds_only_when_its_direction_is_significant() -> None:
    stats = _stats({"a": 1.1, "b": 1.0, "c": 1.2, "d": None},
                   {"b": (0.01, True), "c": (0.5, False), "d": (None, False)})
    claims = [{"claim": "a beats b", "better": "a", "than": "b"},
              {"claim": "b loses to a", "better": "b", "than": "a"},
              {"claim": "a beats c", "better": "a", "than": "c"},
              {"claim": "c beats a", "better": "c", "than": "a"},
              {"claim": "a beats d", "better": "a", "than": "d"}]
    got = [v["verdict"] for v in verdicts(claims, stats)]
    assert got == [HOLDS, FAILS, FAILS, DIRECTION, UNTESTED]
    insignificant = _stats({"a": 1.1, "b": 1.0}, {"b": (0.2, False)})
    assert verdicts(claims[:1], insignificant)[0]["verdict"] == DIRECTION


def test_an_at_least_claim_needs_its_interval_above_the_value_to_hold() -> None:
    claim = [{"claim": "a reaches 1", "method": "a", "at_least": 1.0}]
    assert verdicts(claim, _stats({"a": 1.05}, {}, (1.01, 1.09)))[0]["verdict"] == HOLDS
    assert verdicts(claim, _stats({"a": 1.05}, {}, (0.97, 1.09)))[0]["verdict"] == DIRECTION
    assert verdicts(claim, _stats({"a": 0.98}, {}, (0.95, 1.01)))[0]["verdict"] == FAILS


@pytest.mark.parametrize("text, message", [
    ("- a\n", "expected a mapping with the one key claims"),
    ("claims: []\n", "claims: expected a non-empty list"),
    ("claims:\n  - {claim: x, better: a}\n", r"claims\[0\]: expected the keys claim, better, "
     r"than or claim, method, at_least, got \['better', 'claim'\]"),
    ("claims:\n  - {claim: '', better: a, than: b}\n", r"claims\[0\]\.claim: expected"),
    ("claims:\n  - {claim: x, better: a, than: z}\n", r"claims\[0\]\.than: expected one of "
     r"the experiment's methods \(a, b, c\), got 'z'"),
    ("claims:\n  - {claim: x, better: b, than: c}\n", "b and c are not tested against each "
     "other here"),
    ("claims:\n  - {claim: x, method: a, at_least: yes}\n", r"claims\[0\]\.at_least: expected "
     "a number, got True"),
    ("claims:\n  - {claim: x, method: a, at_least: 1, at_least: 2}\n", "at_least"),
])
def test_a_bad_claims_file_is_refused_naming_the_file_and_the_field(
        tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=message) as e:
        read_claims(str(path), ["a", "b", "c"], {"b": "a", "c": "a"})
    assert str(e.value).startswith(str(path))


def _copy(tmp_path: Path) -> Path:
    out = tmp_path / "fig5"
    shutil.copytree(FIG5, out)
    return out


def test_claims_are_judged_in_the_report_and_kept_for_later_reports(tmp_path: Path) -> None:
    out = _copy(tmp_path)
    claims = tmp_path / "claims.yaml"
    claims.write_text("claims:\n"
                      "  - {claim: 'search beats random', better: mcdags-sa, than: random}\n"
                      "  - {claim: 'reaches the manual design', method: mcdags-sa, "
                      "at_least: 1.0}\n")
    run_experiment("marine", METHODS, 3, str(out), plot_only=True, claims=str(claims))
    data = json.loads((out / "experiment.json").read_text())
    judged = {v["claim"]: v for v in data["claim_verdicts"]}
    stats = data["statistics"]["methods"]
    assert judged["search beats random"]["mean"] == stats["mcdags-sa"]["mean"]
    assert judged["search beats random"]["other_mean"] == stats["random"]["mean"]
    # 3 trials each, every MCDAGS+SA trial above every random one: the direction holds, and
    # with 3 against 3 the smallest two-sided p (0.1) is not significant
    assert judged["search beats random"]["verdict"] == DIRECTION
    assert judged["reaches the manual design"]["verdict"] == HOLDS
    text = (out / "results.md").read_text()
    assert "## Claims" in text and "| search beats random |" in text
    assert "at 10000 distinct evaluations a trial" in text
    (out / "results.md").unlink()  # a later report without --claims judges the same claims
    run_experiment("marine", METHODS, 3, str(out), plot_only=True)
    assert "| reaches the manual design |" in (out / "results.md").read_text()


def test_the_cli_refuses_a_bad_claims_file_in_one_line_and_writes_nothing(
        tmp_path: Path) -> None:
    out = _copy(tmp_path)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    bad = tmp_path / "bad.yaml"
    bad.write_text("claims:\n  - {claim: x, better: mcdags-sa, than: mcts}\n")
    proc = subprocess.run([sys.executable, "-m", "bt_search", "experiment", "marine",
                           "--out", str(out), "--plot-only", "--methods", METHODS,
                           "--trials", "3", "--claims", str(bad)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert f"{bad}: claims[0].than: expected one of the experiment's methods" in proc.stderr
    assert before == {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
