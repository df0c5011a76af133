"""The choice between the compiled build and the source (bt_search.native, setup.py).

The golden episode fingerprints (tests/marine_sim/test_episode_fingerprint.py) hold whichever
build the suite runs on to the recorded episodes; here both builds run side by side in fresh
interpreters, and the choice itself is checked on small stand-in trees.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.machinery
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from bt_search import native

SUFFIX = importlib.machinery.EXTENSION_SUFFIXES[0]


def _record(root: Path, compiled: list[str], files: list[str]) -> Path:
    manifest = root / "_native.json"
    manifest.write_text(json.dumps({"compiled": compiled, "sources": {
        f: hashlib.sha256((root / f).read_bytes()).hexdigest() for f in files}}))
    return manifest


def _tree(root: Path) -> Path:
    """A package ``pkgx`` with ``mod.py`` and a built (here: garbage) extension beside it."""
    (root / "pkgx").mkdir()
    (root / "pkgx" / "__init__.py").write_text("")
    (root / "pkgx" / "mod.py").write_text("WHERE = 'source'\n")
    (root / "pkgx" / f"mod{SUFFIX}").write_bytes(b"not a shared object")
    return _record(root, ["pkgx.mod"], ["pkgx/mod.py"])


def test_a_current_build_is_chosen(tmp_path: Path) -> None:
    manifest = _tree(tmp_path)
    assert native.choose(tmp_path, manifest, {}) == ("compiled", None)
    assert native.stale(tmp_path, json.loads(manifest.read_text())) == []


def test_an_edited_source_falls_back_to_the_source_and_says_which(tmp_path: Path) -> None:
    manifest = _tree(tmp_path)
    (tmp_path / "pkgx" / "mod.py").write_text("WHERE = 'edited'\n")
    mode, why = native.choose(tmp_path, manifest, {})
    assert mode == "pure"
    assert why is not None and why.startswith("pkgx/mod.py changed since the build")
    assert "pip install -e ." in why


def test_a_missing_extension_or_source_or_record_is_not_a_build(tmp_path: Path) -> None:
    manifest = _tree(tmp_path)
    (tmp_path / "pkgx" / f"mod{SUFFIX}").unlink()
    assert native.stale(tmp_path, json.loads(manifest.read_text())) == [
        "the extension of pkgx.mod is missing"]
    (tmp_path / "pkgx" / "mod.py").unlink()
    assert native.stale(tmp_path, json.loads(manifest.read_text()))[0] == (
        "pkgx/mod.py is gone since the build")
    manifest.write_text("{not json")
    assert native.choose(tmp_path, manifest, {})[0] == "pure"
    assert native.stale(tmp_path, {"sources": []}) == ["_native.json is not a build record"]


def test_an_install_that_could_not_compile_says_why(tmp_path: Path) -> None:
    manifest = tmp_path / "_native.json"
    manifest.write_text(json.dumps({"failed": "CompileError: command 'gcc' failed"}))
    mode, why = native.choose(tmp_path, manifest, {})
    assert mode == "pure" and why is not None
    assert why.startswith("the install could not compile (CompileError: command 'gcc' failed)")
    assert "with a C compiler, installing again compiles it" in why


def test_asked_for_or_nothing_built_the_source_runs_without_a_warning(tmp_path: Path) -> None:
    manifest = _tree(tmp_path)
    assert native.choose(tmp_path, manifest, {"BT_SEARCH_NATIVE": "0"}) == ("pure", None)
    assert native.choose(tmp_path, tmp_path / "absent.json", {}) == ("pure", None)


def test_the_source_finder_loads_the_py_beside_an_extension(tmp_path: Path) -> None:
    _tree(tmp_path)
    sys.path.insert(0, str(tmp_path))
    try:
        with pytest.raises(ImportError):  # Python itself prefers the (here broken) extension
            importlib.import_module("pkgx.mod")
        sys.modules.pop("pkgx.mod", None)
        finder = native.SourceFinder(["pkgx"])
        sys.meta_path.insert(0, finder)
        try:
            mod = importlib.import_module("pkgx.mod")
            assert mod.WHERE == "source" and mod.__file__ == str(tmp_path / "pkgx" / "mod.py")
        finally:
            sys.meta_path.remove(finder)
    finally:
        sys.path.remove(str(tmp_path))
        for name in ("pkgx.mod", "pkgx"):
            sys.modules.pop(name, None)


_EPISODES = """
import json, sys
import bt_search.native as native
import marine_sim.world as world
from bt_search.io.scenario_files import scenario_path
from bt_search.scenario.loader import load_scenario
sc = load_scenario(scenario_path(sys.argv[1]))
out = [repr(sc.task.episode(sc.task.manual_tree, 100000 + k, "fast").info) for k in range(3)]
print(json.dumps([native.MODE, world.__file__, out]))
"""


@pytest.mark.skipif(native.MODE != "compiled",
                    reason="no current compiled build (BT_SEARCH_NATIVE=0, or an edited source)")
@pytest.mark.parametrize("scenario", ["marine", "marine-harbour"])
def test_the_compiled_build_plays_the_sources_episodes_bit_for_bit(scenario: str) -> None:
    def run(flag: str) -> list[object]:
        done = subprocess.run([sys.executable, "-c", _EPISODES, scenario], check=True,
                              env={**os.environ, "BT_SEARCH_NATIVE": flag},
                              capture_output=True, text=True)
        return json.loads(done.stdout)  # type: ignore[no-any-return]

    compiled, pure = run("1"), run("0")
    assert compiled[0] == "compiled" and str(compiled[1]).endswith(SUFFIX)
    assert pure[0] == "pure" and str(pure[1]).endswith("world.py")
    assert compiled[2] == pure[2]


@pytest.mark.skipif(native.MODE != "compiled", reason="the suite runs on the source already")
def test_the_source_also_reproduces_the_golden_episodes() -> None:
    """The rest of the suite runs on the compiled build; the recorded episodes hold the
    source to the same record, so the two cannot drift apart unnoticed."""
    root = Path(__file__).resolve().parents[2]
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
         "tests/marine_sim/test_episode_fingerprint.py", "tests/marine_sim/test_kernels.py"],
        cwd=root, env={**os.environ, "BT_SEARCH_NATIVE": "0"}, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout[-2000:]
    assert " passed" in done.stdout and "failed" not in done.stdout


def test_an_install_whose_compiler_fails_goes_on_with_the_source(tmp_path: Path) -> None:
    """setup.py's build with a C compiler that always fails: no extension, a build record
    that says why, and the source runs (about 40 s: mypyc still generates the C)."""
    root = Path(__file__).resolve().parents[2]
    source = tmp_path / "source"
    shutil.copytree(root, source, ignore=shutil.ignore_patterns(
        ".*", "build", "docs", "runs", "tests", "*.egg-info", "__pycache__", "*.so",
        "_native.json"))
    env = {**os.environ, "CC": "false"}
    env.pop("BT_SEARCH_NATIVE", None)
    done = subprocess.run([sys.executable, "setup.py", "build_ext", "--inplace"], cwd=source,
                          env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert not list(source.rglob(f"*{SUFFIX}"))
    record = json.loads((source / "bt_search" / "_native.json").read_text())
    assert record["failed"].startswith("CompileError") and len(record["failed"]) <= 120
    mode, why = native.choose(source, source / "bt_search" / "_native.json", {})
    assert mode == "pure" and why is not None and "could not compile" in why
