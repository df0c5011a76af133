"""The benchmark command runs and reports its figures (their values are not asserted: speed
targets live in the benchmark's output, never in timed tests)."""

from __future__ import annotations

import json
import os
import pathlib
import platform
import subprocess
import sys

import pytest
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_bench_quick_json_on_multiplication() -> None:
    res = subprocess.run([sys.executable, "-m", "bt_search", "bench",
                          str(ROOT / "scenarios" / "multiplication.yaml"), "--quick", "--json"],
                         capture_output=True, text=True, timeout=600, check=False,
                         env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert res.returncode == 0, res.stderr
    figures = json.loads(res.stdout)
    for key in ("runtime_speedup", "parallel_speedup", "executor_overhead_ms_process",
                "peak_rss_mb"):
        assert isinstance(figures[key], float), key
    for key in ("runtime_speedup", "parallel_speedup", "executor_overhead_ms_process"):
        assert figures[f"{key}_min"] <= figures[key] <= figures[f"{key}_max"], key
    assert figures["runtime_speedup"] > 1.0  # compiled closures beat py_trees by far
    assert figures["repeats"] == 3
    assert {"cpu", "cores", "python", "numpy", "pymunk", "chipmunk"} <= set(figures["machine"])
    assert not any(k.startswith("episode_") for k in figures)  # the task does not profile


def _bench(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "bt_search", "bench",
                           str(ROOT / "scenarios" / "multiplication.yaml"), *args],
                          capture_output=True, text=True, timeout=600, check=False,
                          env=dict(os.environ, PYTHONPATH=str(ROOT)))


def test_bench_search_reports_every_trial_and_a_row_per_method() -> None:
    res = _bench("--search", "--methods", "mcdags,random", "--seeds", "2",
                 "--max-evaluations", "300", "--target", "0.6", "--workers", "1", "--json")
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert [r["method"] for r in out["rows"]] == ["mcdags", "random"]
    trials = out["trials"]
    assert [(t["method"], t["seed"]) for t in trials] == [
        ("mcdags", 0), ("mcdags", 1), ("random", 0), ("random", 1)]
    for t in trials:
        # a trial stops at its first evaluation reaching the target, or at the budget
        assert t["evaluations"] <= 300
        assert t["reached"] == (t["final_reward"] >= 0.6)
        if t["reached"]:
            assert t["evaluations"] == t["evaluations_to_target"]
    text = _bench("--search", "--methods", "random", "--seeds", "1", "--max-evaluations",
                  "50", "--workers", "1")
    assert text.returncode == 0, text.stderr
    assert "| random | 0/1 |" in text.stdout  # 50 random trees never reach 1.0


def test_bench_search_rejects_an_unknown_method() -> None:
    res = _bench("--search", "--methods", "mcdgs")
    assert res.returncode == 2
    assert "unknown method 'mcdgs'" in res.stderr and "mcdags" in res.stderr
    assert "Traceback" not in res.stderr


def test_bench_search_runs_every_trial_with_a_setting_changed() -> None:
    from bt_search.experiments.search_bench import with_settings
    from bt_search.scenario.loader import load_scenario, scenario_from_mapping

    sc = load_scenario(ROOT / "scenarios" / "multiplication.yaml")
    changed = with_settings(sc, ["selection=authors", "uct_c=0.8"])
    travelled = scenario_from_mapping(json.loads(changed.to_json())).learning  # to a worker
    assert (travelled.selection, travelled.uct_constant) == ("authors", 0.8)
    assert travelled.length_bias == sc.learning.length_bias == 2.0, "the file's keys stay"
    args = ("--search", "--methods", "mcdags", "--seeds", "1", "--max-evaluations", "300",
            "--workers", "1", "--json")
    ours, authors = (json.loads(_bench(*args, *extra).stdout)
                     for extra in ((), ("--set", "selection=authors")))
    assert authors["settings"] == ["selection=authors"] and ours["settings"] == []
    assert ours["trials"][0]["best_tree"] != authors["trials"][0]["best_tree"]


def test_bench_search_rejects_a_bad_setting_in_one_line() -> None:
    for item, message in (("selection=ucb", "--set selection=ucb: learning.selection: "
                           "unknown value 'ucb'"),
                          ("uct_c=-1", "learning.uct_c: expected a number >= 0"),
                          ("method=random", "--set method: set by every trial itself"),
                          ("selection", "--set selection: expected KEY=VALUE")):
        res = _bench("--search", "--methods", "mcdags", "--seeds", "1", "--set", item)
        assert res.returncode == 2, item
        assert message in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr


def test_bench_search_out_keeps_each_trial_and_resumes_with_the_same_trials(
        tmp_path: pathlib.Path) -> None:
    out = tmp_path / "b"
    args = ("--search", "--methods", "mcdags,random", "--max-evaluations", "200",
            "--target", "0.7", "--workers", "2", "--json", "--out", str(out))
    whole = json.loads(_bench(*args, "--seeds", "2").stdout)
    assert sorted(os.listdir(out / "trials")) == [
        "mcdags-seed0.json", "mcdags-seed1.json", "random-seed0.json", "random-seed1.json"]
    # as if interrupted: two trials lost; the rerun makes exactly those and the same answer
    kept = {n: (out / "trials" / n).stat().st_mtime_ns for n in ("mcdags-seed0.json",
                                                                 "random-seed1.json")}
    for name in ("mcdags-seed1.json", "random-seed0.json"):
        (out / "trials" / name).unlink()
    again = json.loads(_bench(*args, "--seeds", "2").stdout)
    assert {n: (out / "trials" / n).stat().st_mtime_ns for n in kept} == kept
    strip = [{k: v for k, v in t.items() if k != "seconds"} for t in whole["trials"]]
    assert [{k: v for k, v in t.items() if k != "seconds"} for t in again["trials"]] == strip
    assert again["rows"][0]["reached"] == whole["rows"][0]["reached"]
    # a third seed extends it; another budget in the same folder is refused
    more = json.loads(_bench(*args, "--seeds", "3").stdout)
    assert [(t["method"], t["seed"]) for t in more["trials"]] == [
        ("mcdags", 0), ("mcdags", 1), ("mcdags", 2), ("random", 0), ("random", 1), ("random", 2)]
    res = _bench("--search", "--methods", "mcdags", "--seeds", "1", "--max-evaluations", "300",
                 "--target", "0.7", "--workers", "1", "--out", str(out))
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1
    assert (f"--out {out}: it holds a benchmark with a different max_evaluations (200 there, "
            "300 now)") in res.stderr
    # a learning setting is named by its key path; the file's own budget and rounds are not
    # the folder's (every trial sets them), so a changed one still resumes
    res = _bench(*args, "--seeds", "1", "--set", "length_bias=3")
    assert res.returncode == 2 and "a different scenario.learning.length_bias" in res.stderr
    spec_path = out / "bench-search.json"
    spec = json.loads(spec_path.read_text())
    spec["scenario"]["learning"].update(max_evaluations=77, rounds=3)
    spec_path.write_text(json.dumps(spec), encoding="utf-8")
    assert json.loads(_bench(*args, "--seeds", "3").stdout)["trials"] == more["trials"]


def test_bench_refuses_the_flags_of_the_other_benchmark() -> None:
    for args, message in ((("--quick", "--seeds", "3"), "bench: --seeds is a flag of bench "
                           "--search"),
                          (("--out", "x"), "bench: --out is a flag of bench --search"),
                          (("--search", "--quick"), "bench --search: --quick is a flag of "
                           "the speed figures")):
        res = _bench(*args)
        assert res.returncode == 2, args
        assert message in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr


# --- episode figures, side by side, and the machine ------------------------------------------
def _short(tmp_path: pathlib.Path, name: str) -> pathlib.Path:
    """Shipped scenario ``name`` with one-minute episodes (fast to time)."""
    from bt_search.io.scenario_files import scenario_path

    with open(scenario_path(name), encoding="utf-8") as f:
        data = yaml.safe_load(f)
    data["task_params"]["duration_s"] = 60
    path = tmp_path / f"{name}-short.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def _spread_keys(figures: dict, key: str) -> None:
    assert figures[f"{key}_min"] <= figures[key] <= figures[f"{key}_max"], key


def test_alternate_reverses_the_order_every_other_round() -> None:
    from bt_search.experiments.measure import alternate, spread

    calls: list[str] = []
    out = alternate({"a": lambda: calls.append("a") or 1.0,
                     "b": lambda: calls.append("b") or 2.0}, 4)
    assert calls == ["a", "b", "b", "a", "a", "b", "b", "a"]
    assert out == {"a": [1.0] * 4, "b": [2.0] * 4}
    assert spread("x", [3.0, 1.0, 2.0], 1, 10.0) == {"x": 20.0, "x_min": 10.0, "x_max": 30.0}


def test_machine_names_the_cpu_and_the_libraries() -> None:
    from bt_search.experiments.measure import machine

    m = machine()
    assert m["cores"] >= 1 and m["cpu"] and m["python"].split()[1] == platform.python_version()
    import numpy
    import pymunk

    assert (m["numpy"], m["pymunk"], m["chipmunk"]) == (numpy.__version__, pymunk.version,
                                                         pymunk.chipmunk_version)
    json.dumps(m)


def test_episode_figures_split_the_episode_into_parts(tmp_path: pathlib.Path) -> None:
    from bt_search.experiments.episode_bench import EPISODE_PARTS, episode_figures
    from bt_search.scenario.loader import load_scenario

    figures = episode_figures(load_scenario(_short(tmp_path, "marine")), quick=True)
    shares = [figures[f"episode_{p}_share"] for p in (*EPISODE_PARTS, "other")]
    assert all(s > 0 for s in shares[:-1]) and abs(sum(shares) - 1.0) < 0.01
    for key in ("episode_ms", "episode_ms_py_trees", "episode_pymunk_ms", "episode_over_pymunk",
                "episode_over_pymunk_py_trees"):
        _spread_keys(figures, key)
    assert "episode_over_physics" not in figures and "episode_physics_share" not in figures
    assert figures["fresh_setup_ms"] > 0 and 0 < figures["fresh_setup_share"] < 1


def test_compare_scenario_times_both_scenarios(tmp_path: pathlib.Path) -> None:
    from bt_search.experiments.episode_bench import compare_figures
    from bt_search.scenario.loader import load_scenario

    family, fixed = (load_scenario(_short(tmp_path, n)) for n in ("marine", "marine-fixed"))
    figures = compare_figures(family, fixed, quick=True)
    assert figures["compare_scenario"] == "marine-fixed"
    for key in ("compare_episode_ms", "compare_episode_ms_other", "episode_cost_ratio"):
        _spread_keys(figures, key)


def test_baseline_python_times_the_same_episodes_in_a_subprocess(tmp_path: pathlib.Path) -> None:
    """sys.executable as the baseline: the worker path end to end, offline and fast."""
    from bt_search.experiments.baseline import baseline_figures, probe

    hello = probe(sys.executable)
    assert hello["bt_search"] and hello["python_version"] == platform.python_version()
    ours = _short(tmp_path, "marine-fixed")
    theirs = tmp_path / "baseline" / ours.name  # the baseline's own copy of the scenario
    theirs.parent.mkdir()
    theirs.write_text(ours.read_text(encoding="utf-8"), encoding="utf-8")
    figures = baseline_figures(str(ours), sys.executable, [100000, 100001], 2, str(theirs))
    assert figures["baseline"]["python"] == sys.executable
    assert figures["baseline"]["scenario"] == str(theirs)
    assert figures["baseline_same_tree"] and figures["baseline_same_rewards"]
    for key in ("episode_ms_ours", "episode_ms_baseline", "episode_throughput_vs_baseline"):
        _spread_keys(figures, key)
    json.dumps(figures)


def test_a_scenario_the_baseline_cannot_load_is_one_line_naming_it(tmp_path: pathlib.Path) -> None:
    from bt_search.errors import UserInputError
    from bt_search.experiments.baseline import baseline_figures

    ours = _short(tmp_path, "marine-fixed")
    newer = tmp_path / "newer.yaml"  # a key the baseline does not know
    newer.write_text(ours.read_text(encoding="utf-8").replace(
        "task_params:\n", "task_params:\n  warp_drive: 9\n"), encoding="utf-8")
    with pytest.raises(UserInputError) as err:
        baseline_figures(str(ours), sys.executable, [100000], 1, str(newer))
    message = str(err.value)
    assert message.startswith(f"--baseline-python {sys.executable}: the worker stopped: ")
    assert "warp_drive" in message and "\n" not in message


def test_bench_rejects_bad_side_by_side_flags_in_one_line(tmp_path: pathlib.Path) -> None:
    not_python = tmp_path / "python"
    not_python.write_text("#!/bin/sh\necho hello\n")
    not_python.chmod(0o755)
    fixed = str(_short(tmp_path, "marine-fixed"))
    for args, message in (
            ((fixed, "--baseline-python", str(tmp_path / "nowhere")),
             "--baseline-python " + str(tmp_path / "nowhere") + ": no such executable file"),
            ((fixed, "--baseline-python", str(tmp_path)), "no such executable file"),
            ((fixed, "--baseline-python", str(not_python)), "it does not run bt-search"),
            ((fixed, "--baseline-scenario", fixed), "--baseline-scenario " + fixed
             + ": only with --baseline-python"),
            ((fixed, "--baseline-python", sys.executable, "--baseline-scenario",
              str(tmp_path / "nowhere.yaml")), "nowhere.yaml: no such file"),
            ((fixed, "--compare-scenario", "marine-nowhere"), "--compare-scenario: marine-nowhere: "),
            ((fixed, "--compare-scenario", str(not_python)), "--compare-scenario: "),
            ((str(ROOT / "scenarios" / "multiplication.yaml"),
              "--compare-scenario", fixed), "--compare-scenario: scenario 'multiplication'"),
            ((fixed, "--baseline-python", sys.executable, "--compare-scenario",
              str(ROOT / "scenarios" / "multiplication.yaml")),
             "has no manual tree")):
        res = subprocess.run([sys.executable, "-m", "bt_search", "bench", *args, "--quick"],
                             capture_output=True, text=True, timeout=120, check=False,
                             env=dict(os.environ, PYTHONPATH=str(ROOT)))
        assert res.returncode == 2, (args, res.stderr)
        assert message in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr
        assert "Traceback" not in res.stderr and not res.stdout


def test_the_bench_times_episodes_as_an_evaluation_runs_them() -> None:
    """With the collector paused, as ``run_episodes`` runs each episode (so the bench's
    figures are what an evaluation pays), and back on after."""
    import gc

    from bt_search.experiments.episode_bench import episode_seconds

    seen: list[bool] = []

    class Task:
        def episode(self, tree: object, seed: int, runtime: str) -> None:
            seen.append(gc.isenabled())

    assert gc.isenabled()
    episode_seconds(Task(), None, [1, 2, 3], "fast")  # type: ignore[arg-type]
    assert seen == [False, False, False] and gc.isenabled()
