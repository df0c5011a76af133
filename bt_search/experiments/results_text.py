"""The Markdown of an experiment's results (``results.md``): the table of methods with their
statistics, the rounds each trial ran, and the notes (:mod:`bt_search.experiments.report`
writes it)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from bt_search.io.plots import VARIANT_SEP, display_name, split_row_key
from bt_search.scenario.loader import Scenario
from bt_search.search.settings import VARIANTS

__all__ = ["REFERENCE", "TRIALS_PNG", "markdown"]

TRIALS_PNG = "trials.png"
REFERENCE = "mcdags-sa"
"""The method the others are tested against (the experiment's first method when absent)."""


def _pm(mean: float | None, sem: float | None) -> str:
    if mean is None:
        return "–"
    return f"{mean:.4g} ± {sem or 0.0:.2g}"


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def _num(v: float | None) -> str:
    return "–" if v is None else f"{v:.4g}"


def _p(p: float | None) -> str:
    return "–" if p is None else (f"{p:.2g}" if p >= 0.001 else f"{p:.1e}")


def _statistics_note(stats: Mapping[str, Any], given_first: str) -> str:
    ref = stats["reference"]
    boot = stats["bootstrap"]
    tested = sum(c["p"] is not None for c in stats["comparisons"])
    return (f"*Statistics* on the trials' {stats['label']}: the 95% {boot['method']} "
            f"bootstrap interval of the mean ({boot['resamples']} resamples, seed "
            f"{boot['seed']}; none for one trial), and each method against "
            f"{display_name(ref)} (`{ref}`"
            + ("" if stats["reference_is_default"] else
               f", the first method given: `{REFERENCE}` is not in this experiment")
            + f"): {stats['test']}, p Holm-corrected over the {tested} tests made (a method "
            f"with fewer than 2 trials, or a reference with fewer, is not tested); "
            f"significant: corrected p ≤ {stats['alpha']}. *Paired p*: trial k of every "
            f"method learns with the same seed, so the trials pair up by seed: "
            f"{stats.get('paired_test', 'not computed')}, Holm-corrected over its own "
            f"tests; * marks corrected p ≤ {stats['alpha']}."
            + ("" if not _own_references(stats) else
               f" With settings variants, each row of a variant is tested against "
               f"{display_name(ref)} in the same settings, and that row against "
               f"{display_name(ref)} (what the scenario's own settings add): the "
               f"*Tested against* column."))


def _own_references(stats: Mapping[str, Any]) -> bool:
    """Is some row tested against another reference than the experiment's?"""
    return any(r != stats["reference"] for r in stats.get("references", {}).values())


def _statistics_cells(stats: Mapping[str, Any], method: str) -> list[str]:
    """The table's cells of ``method``: interval, corrected p (raw p), significant."""
    d = stats["methods"][method]
    test = next((c for c in stats["comparisons"] if c["method"] == method), None)
    ci = "–" if d["ci_low"] is None else f"[{d['ci_low']:.4g}, {d['ci_high']:.4g}]"
    paired = next((c for c in stats.get("paired_comparisons", []) if c["method"] == method),
                  None)
    if method == stats["reference"]:
        return [ci, "(reference)", "–", "(reference)"]
    pair = ("–" if paired is None else
            _starred(paired["p"], paired["p_holm"], paired["significant"]))
    if test is None or test["p"] is None:
        return [ci, "–", "too few trials", pair]
    return [ci, f"{_p(test['p_holm'])} (raw {_p(test['p'])})",
            "yes" if test["significant"] else "no", pair]


def _statistics_head(stats: Mapping[str, Any]) -> list[str]:
    ref = stats["reference"]
    shown = {"normalized": "normalized", "reward": "final reward"}
    what = shown.get(stats["measure"], stats["label"])
    return [f"95% CI ({what})", f"p vs {display_name(ref)} (Holm)",
            f"Significant at {stats['alpha']}", "Paired p (Holm)"]


def _to_optimum(row: Mapping[str, Any]) -> str:
    all_, reached = (row.get("evaluations_to_optimum_median"),
                     row.get("evaluations_to_optimum_median_reached"))
    return (f"{'> budget' if all_ is None else f'{all_:.0f}'} "
            f"({'–' if reached is None else f'{reached:.0f}'})")


def _speed_p(row: Mapping[str, Any], stats: Mapping[str, Any]) -> str:
    if row["method"] == stats["reference"]:
        return "(reference)"
    return _starred(row.get("speed_p"), row.get("speed_p_holm"), row.get("speed_significant"))


def _starred(p: float | None, p_holm: float | None, significant: bool | None) -> str:
    """A test's cell: corrected p (raw p), * when significant; – when not tested."""
    if p is None:
        return "–"
    return f"{_p(p_holm)} (raw {_p(p)})" + (" *" if significant else "")


def _rounds_lines(rows: Sequence[Mapping[str, Any]],
                  found: Mapping[str, Sequence[Mapping[str, Any]]]) -> list[str]:
    lines = ["Rounds per trial, by the search each ran (a round the budget cut counts; a "
             "round's climb is part of it):", ""]
    for r in rows:
        cells = [_round_text(b) for b in found[r["method"]]]
        lines.append(f"- {r['name']} (`{r['method']}`): " + ("; ".join(cells) or "–"))
    return lines


def _round_text(best: Mapping[str, Any]) -> str:
    phases = best.get("round_phases")
    if not isinstance(phases, dict):
        return "?"
    return " + ".join(f"{n} {phase}" for phase, n in phases.items()) or "0"


def markdown(sc: Scenario, spec: Mapping[str, Any], rows: Sequence[Mapping[str, Any]],
              has_manual: bool, optimum: float | None, missing: Sequence[str],
              stats: Mapping[str, Any], found: Mapping[str, Sequence[Mapping[str, Any]]],
              warnings: Sequence[str], given_first: str,
              short: Sequence[str] = (), same: Sequence[str] = ()) -> str:
    budget = spec.get("max_evaluations")
    lines = [f"# Experiment: {sc.name}", ""]
    what = (f"Scenario `{spec['source']}` (task `{sc.task_id}`); trial *k* learns with seed "
            f"{sc.seed} + *k*; budget: "
            + (f"{budget} distinct evaluations per trial" if budget else
               f"{sc.learning.rounds} rounds of {sc.learning.samples_per_round} samples")
            + f", f(b) over {_plural(sc.learning.episodes_per_evaluation, 'training episode')}.")
    lines += [what, ""]
    chosen = ("the tree chosen among the search's best on "
              f"{sc.learning.validation_episodes} validation worlds"
              if sc.learning.validation_episodes else "the search's best tree")
    notes = [f"*Final reward*: the f(b) of each trial's answer ({chosen}) on its training "
             "seeds."]
    if has_manual:
        notes.append(f"*Normalized*: the answer's held-out mean reward divided by the "
                     f"manual design's, both on {spec['heldout_episodes']} episodes from "
                     f"seed {spec['heldout_seed']}"
                     + (f" (manual design: {spec['manual_heldout']['mean']:.4g} ± "
                        f"{spec['manual_heldout']['sem']:.2g})"
                        if isinstance(spec.get("manual_heldout"), dict) else "") + ".")
    if optimum is not None:
        notes.append(f"*Reached optimum*: trials whose final reward is the optimum, "
                     f"{optimum:#.3g}. *Evaluations to optimum*: the median over all "
                     "trials of the first evaluation whose best training reward is the "
                     "optimum, a trial that never gets there counted as beyond the budget "
                     "(\"> budget\" when half or more do not), then in brackets the median "
                     "over the trials that got there; its p: the same test on these "
                     "evaluations, every trial that never got there ranked last, Holm-"
                     "corrected.")
    if stats["measure"] == "heldout_mean":
        notes.append(f"*Held-out*: the answer's mean reward on "
                     f"{_plural(int(spec['heldout_episodes']), 'episode')} from seed "
                     f"{spec['heldout_seed']}.")
    variants = sorted({split_row_key(r["method"])[1] for r in rows} - {"ours"})
    for v in variants:
        changes = ", ".join(f"`{k}: {x}`" for k, x in VARIANTS[v][1].items())
        notes.append(f"*{VARIANTS[v][0].capitalize()}* (rows `METHOD{VARIANT_SEP}{v}`): the "
                     f"same scenario and seeds with {changes}.")
    notes.append(_statistics_note(stats, given_first))
    lines += [" ".join(notes), ""]
    against = _own_references(stats)
    head = ["Method", "Trials", *(["Tested against"] if against else []),
            "Final reward (mean ± s.e.)", "Median", "Best"]
    if has_manual:
        head += ["Normalized (mean ± s.e.)", "Normalized median", "Normalized best"]
    if stats["measure"] == "heldout_mean":
        head.append("Held-out (mean ± s.e.)")
    head += _statistics_head(stats)
    if optimum is not None:
        head += ["Reached optimum", "Evaluations to optimum: median (of reached)",
                 f"p vs {display_name(stats['reference'])} (Holm), evaluations"]
    head.append("Rounds: search / SA (mean)")
    lines += ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for r in rows:
        ref = stats.get("references", {}).get(r["method"])
        cells = [f"{r['name']} (`{r['method']}`)", str(r["trials"]),
                 *([("(reference)" if ref is None else f"`{ref}`")] if against else []),
                 _pm(r["reward_mean"], r["reward_sem"]), _num(r["reward_median"]),
                 _num(r["reward_best"])]
        if has_manual:
            cells += [_pm(r["normalized_mean"], r["normalized_sem"]),
                      _num(r["normalized_median"]), _num(r["normalized_best"])]
        if stats["measure"] == "heldout_mean":
            cells.append(_pm(r["heldout_mean"], r["heldout_sem"]))
        cells += _statistics_cells(stats, r["method"])
        if optimum is not None:
            cells += [f"{r['reached_optimum']} / {r['trials']}", _to_optimum(r),
                      _speed_p(r, stats)]
        cells.append(f"{_num(r.get('search_rounds_mean'))} / {_num(r.get('sa_rounds_mean'))}")
        lines.append("| " + " | ".join(cells) + " |")
    if missing:
        lines += ["", f"Not finished ({len(missing)}): " + ", ".join(missing) + "."]
    if warnings:
        for w in warnings:
            lines += ["", f"**Warning: no SA round ran.** {w}."]
    for w in short:
        lines += ["", f"**Warning: the budget was not spent.** {w}."]
    for w in same:
        lines += ["", f"**The same runs.** {w}."]
    lines += ["", f"![Per-trial results]({TRIALS_PNG})", "", *_rounds_lines(rows, found)]
    return "\n".join(lines) + "\n"
