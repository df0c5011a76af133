"""Scenario files by name (bt_search.io.scenario_files): the shipped ones, a registered
folder's, and where the files live."""

from __future__ import annotations

import pathlib
import types

import pytest

from bt_search.errors import ScenarioError
from bt_search.io import scenario_files
from bt_search.io.scenario_files import load_scenario_arg, scenario_path, shipped_scenarios

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_shipped_scenarios_are_found_by_name() -> None:
    shipped = shipped_scenarios()
    assert {"marine", "marine-crosscurrent", "marine-harbour", "multiplication"} <= set(shipped)
    assert shipped["marine"] == str(ROOT / "scenarios" / "marine.yaml")
    assert scenario_path("marine") == scenario_path("marine.yaml") == shipped["marine"]
    assert load_scenario_arg("multiplication").task_id == "multiplication"


def test_an_existing_path_wins_over_a_name(tmp_path: pathlib.Path,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "marine").write_text("name: mine\ntask: multiplication\n")
    monkeypatch.chdir(tmp_path)
    assert scenario_path("marine") == "marine"
    assert load_scenario_arg("marine").name == "mine"


def test_unknown_names_and_old_paths_get_one_line_errors() -> None:
    with pytest.raises(ScenarioError, match=r"^marin: no such file, and no shipped scenario "
                       r"of that name \(did you mean 'marine'\?\); the shipped scenarios: "):
        scenario_path("marin")
    with pytest.raises(ScenarioError, match=r"^elsewhere/scenarios/marine.yaml: no such file; the "
                       r"shipped scenario 'marine' is .*/scenarios/marine.yaml "
                       r"\(give its name: marine\)$"):
        load_scenario_arg("elsewhere/scenarios/marine.yaml")


def test_a_registered_folder_is_searched_and_any_yaml_in_it_found(
        tmp_path: pathlib.Path, monkeypatch: pytest.MonkeyPatch) -> None:
    package = tmp_path / "thirdparty_scenarios"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "arena.yaml").write_text("name: arena\ntask: multiplication\n")
    (package / "notes.txt").write_text("not a scenario")
    monkeypatch.syspath_prepend(str(tmp_path))
    fake = [types.SimpleNamespace(name="third", value="thirdparty_scenarios")]
    monkeypatch.setattr(scenario_files, "entry_points", lambda group: fake)
    shipped = shipped_scenarios()
    assert shipped["arena"] == str(package / "arena.yaml") and "notes" not in shipped
    assert load_scenario_arg("arena").name == "arena"
    (package / "later.yaml").write_text("name: later\ntask: multiplication\n")
    assert "later" in shipped_scenarios()  # a file added to the folder needs no registration


def test_scenario_files_live_in_the_top_level_folder_only() -> None:
    """One copy of each file, in scenarios/ (installed as bt_search.scenarios): none left in
    a package folder, where it would be a second copy or a file no name finds."""
    stray = sorted(p.relative_to(ROOT).as_posix()
                   for package in ("bt_search", "marine_sim") for p in (ROOT / package).rglob("*.yaml"))
    assert not stray, f"scenario files outside scenarios/: {stray}"
    files = {p.stem: str(p) for p in (ROOT / "scenarios").glob("*.yaml")}
    assert {name: shipped_scenarios()[name] for name in files} == files
