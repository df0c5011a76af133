"""Claims: what a paper (or a user) says of an experiment's methods, each judged on its
measurements (``bt-search experiment ... --claims FILE``).

A claims file is YAML::

    claims:
      - claim: "Our full method significantly outperforms MCTS+SA"   # quoted or paraphrased
        better: mcdags-sa
        than: mcts-sa
      - claim: "MCDAGS+SA reaches the manual design (1.0)"
        method: mcdags-sa
        at_least: 1.0

``better``/``than`` names two methods (rows) that the experiment tests against each other
(every method is tested against its reference: :func:`bt_search.experiments.report.
references`); ``method``/``at_least`` a method and a value of the statistics' measure (the
held-out normalized reward where there is a manual design). The verdict, on the trials the
folder holds:

- ``better``: **holds** when the first method's mean is above the second's and their
  two-sided Mann-Whitney test is significant after Holm's correction (the report's own
  test); **holds in direction only** when the mean is above but the test is not
  significant; **does not hold** when it is not above; **not tested** when the test could
  not be made (fewer than 2 trials).
- ``at_least``: **holds** when the 95% bootstrap interval of the mean lies at or above the
  value; **holds in direction only** when the mean does; **does not hold** otherwise.

The file is read once and kept in ``experiment.json`` (``claims``), so a later
``--plot-only`` judges the same claims again; the verdicts are in ``results.md`` and
``experiment.json`` (``claim_verdicts``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from bt_search.errors import ScenarioError
from bt_search.scenario.loader import read_text_file, yaml_data

MAX_CLAIMS_BYTES = 100_000
HOLDS, DIRECTION, FAILS, UNTESTED = ("holds", "holds in direction only", "does not hold",
                                     "not tested")
_KINDS = ({"claim", "better", "than"}, {"claim", "method", "at_least"})


def read_claims(path: str, methods: Sequence[str], references: Mapping[str, str]
                ) -> list[dict[str, Any]]:
    """The claims of the file ``path``, checked against the experiment's ``methods`` and
    what each is tested against (``references``: method -> reference)."""
    data = yaml_data(read_text_file(path, "a claims file", MAX_CLAIMS_BYTES), path)
    if not isinstance(data, dict) or set(data) != {"claims"}:
        raise ScenarioError(f"{path}: expected a mapping with the one key claims")
    items = data["claims"]
    if not isinstance(items, list) or not items:
        raise ScenarioError(f"{path}: claims: expected a non-empty list")
    tested = {frozenset(p) for p in references.items()}
    out = []
    for k, item in enumerate(items):
        where = f"{path}: claims[{k}]"
        keys = set(item) if isinstance(item, dict) else set()
        if keys not in _KINDS:
            raise ScenarioError(f"{where}: expected the keys claim, better, than or claim, "
                                f"method, at_least, got {sorted(keys) or item!r}")
        if not isinstance(item["claim"], str) or not item["claim"].strip():
            raise ScenarioError(f"{where}.claim: expected the claim's text")
        names = ("better", "than") if "better" in keys else ("method",)
        for name in names:
            if item[name] not in methods:
                raise ScenarioError(f"{where}.{name}: expected one of the experiment's "
                                    f"methods ({', '.join(methods)}), got {item[name]!r}")
        if "better" in keys and frozenset((item["better"], item["than"])) not in tested:
            raise ScenarioError(f"{where}: {item['better']} and {item['than']} are not tested "
                                "against each other here (each method is tested against "
                                "its reference)")
        if "at_least" in keys and (isinstance(item["at_least"], bool)
                                   or not isinstance(item["at_least"], int | float)):
            raise ScenarioError(f"{where}.at_least: expected a number, got "
                                f"{item['at_least']!r}")
        out.append(dict(item))
    return out


def verdicts(claims: Sequence[Mapping[str, Any]], stats: Mapping[str, Any]
             ) -> list[dict[str, Any]]:
    """Each claim with its verdict and the figures it rests on (see the module docstring)."""
    methods = stats["methods"]
    tests = {frozenset((c["method"], c["reference"])): c for c in stats["comparisons"]}
    out = []
    for claim in claims:
        row: dict[str, Any] = dict(claim)
        if "better" in claim:
            a, b = methods[claim["better"]], methods[claim["than"]]
            test = tests.get(frozenset((claim["better"], claim["than"])), {})
            p = test.get("p_holm")
            row.update(mean=a["mean"], other_mean=b["mean"], p_holm=p)
            if a["mean"] is None or b["mean"] is None or p is None:
                row["verdict"] = UNTESTED
            elif a["mean"] <= b["mean"]:
                row["verdict"] = FAILS
            else:
                row["verdict"] = HOLDS if test.get("significant") else DIRECTION
        else:
            d = methods[claim["method"]]
            row.update(mean=d["mean"], ci_low=d["ci_low"], ci_high=d["ci_high"])
            if d["mean"] is None:
                row["verdict"] = UNTESTED
            elif d["ci_low"] is not None and d["ci_low"] >= claim["at_least"]:
                row["verdict"] = HOLDS
            else:
                row["verdict"] = DIRECTION if d["mean"] >= claim["at_least"] else FAILS
        out.append(row)
    return out


def report(spec: Mapping[str, Any], stats: Mapping[str, Any]) -> tuple[str, dict[str, Any]]:
    """The claims' part of an experiment's report: the Markdown to append to results.md and
    the keys for experiment.json (``claims``, ``claim_verdicts``); nothing without claims."""
    if not spec.get("claims"):
        return "", {}
    judged = verdicts(spec["claims"], stats)
    text = "\n".join(markdown_lines(judged, stats, spec.get("max_evaluations")))
    return "\n" + text + "\n", {"claims": spec["claims"], "claim_verdicts": judged}


def markdown_lines(rows: Sequence[Mapping[str, Any]], stats: Mapping[str, Any],
                   budget: int | None) -> list[str]:
    """The claims section of results.md (``budget``: the trials' distinct evaluations)."""
    n = {m: len(d["values"]) for m, d in stats["methods"].items()}
    at = f" at {budget} distinct evaluations a trial" if budget else ""
    lines = ["## Claims", "",
             f"Each claim judged{at} on {stats['label']} (bootstrap interval, and the "
             "two-sided Mann-Whitney test with Holm's correction of the table above; "
             "bt_search/experiments/claims.py says how).", "",
             "| claim | measured | verdict |", "|---|---|---|"]
    for r in rows:
        if "better" in r:
            measured = (f"`{r['better']}` {_f(r['mean'])} ({n[r['better']]} trials) against "
                        f"`{r['than']}` {_f(r['other_mean'])} ({n[r['than']]}), Holm p "
                        f"{_f(r['p_holm'])}")
        else:
            measured = (f"`{r['method']}` {_f(r['mean'])}, 95% CI [{_f(r['ci_low'])}, "
                        f"{_f(r['ci_high'])}] ({n[r['method']]} trials); claimed: at least "
                        f"{r['at_least']:g}")
        lines.append(f"| {r['claim']} | {measured} | **{r['verdict']}** |")
    return lines


def _f(v: float | None) -> str:
    return "–" if v is None else f"{v:.4g}"
