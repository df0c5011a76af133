"""The choice between the compiled build and the source (bt_search.native, setup.py).

The golden episode fingerprints (tests/marine_sim/test_episode_fingerprint.py) hold whichever
build the suite runs on to the recorded episodes; here both builds run side by side in fresh
interpreters, and the choice itself is checked on small stand-in trees.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.machinery
import importlib.util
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


def _setup_module() -> object:
    """setup.py as a module (its build runs only as ``__main__``)."""
    root = Path(__file__).resolve().parents[2]
    spec = importlib.util.spec_from_file_location("bt_search_setup", root / "setup.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_build_records_only_the_compiled_modules_own_files(tmp_path: Path) -> None:
    """An edit to a module the compiled ones import but that is not compiled (a comment in
    bt_search/errors.py, say) keeps the build: it runs as Python anyway."""
    setup = _setup_module()
    compiled: list[str] = setup.COMPILED  # type: ignore[attr-defined]
    record = setup.sources(compiled)  # type: ignore[attr-defined]
    assert sorted(record) == sorted(compiled) and "bt_search/errors.py" not in record
    root = Path(__file__).resolve().parents[2]
    for rel in ["bt_search/errors.py", *compiled[:2]]:
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(root / rel, tmp_path / rel)
    for rel in compiled[:2]:
        (tmp_path / rel).with_name(Path(rel).stem + SUFFIX).write_bytes(b"built")
    manifest = _record(tmp_path, [c.removesuffix(".py").replace("/", ".") for c in compiled[:2]],
                       compiled[:2])
    with (tmp_path / "bt_search" / "errors.py").open("a") as f:
        f.write("# an edited comment\n")
    assert native.choose(tmp_path, manifest, {}) == ("compiled", None)
    with (tmp_path / compiled[0]).open("a") as f:
        f.write("# an edited comment\n")
    assert native.choose(tmp_path, manifest, {})[0] == "pure"


def test_no_compiled_module_imports_a_final_of_a_module_left_as_python() -> None:
    """mypyc inlines an imported ``Final`` constant: one that a compiled module took from a
    module it does not compile would keep its old value after an edit the build record,
    which holds only the compiled files, does not see."""
    import ast

    root = Path(__file__).resolve().parents[2]
    compiled: list[str] = _setup_module().COMPILED  # type: ignore[attr-defined]
    names = {c.removesuffix(".py").replace("/", ".") for c in compiled}
    bad = []
    for rel in compiled:
        for node in ast.walk(ast.parse((root / rel).read_text())):
            if not (isinstance(node, ast.ImportFrom) and node.module and node.level == 0
                    and node.module.split(".")[0] in native.PACKAGES
                    and node.module not in names):
                continue
            base = root.joinpath(*node.module.split("."))
            path = base.with_suffix(".py") if base.with_suffix(".py").is_file() \
                else base / "__init__.py"
            finals = {t.target.id for t in ast.parse(path.read_text()).body
                      if isinstance(t, ast.AnnAssign) and isinstance(t.target, ast.Name)
                      and "Final" in ast.unparse(t.annotation)} if path.is_file() else set()
            bad += [f"{rel}: {node.module}.{a.name}" for a in node.names if a.name in finals]
    assert not bad, bad


def test_a_mypyc_failure_installs_the_source_and_records_why(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """mypyc prints its type errors and exits: the install goes on pure, as without a C
    compiler, and the record says why (bt_search.native then warns at each run)."""
    mypyc_build = pytest.importorskip("mypyc.build")

    def failing(*args: object, **kwargs: object) -> None:
        print("marine_sim/world.py:12: error: Incompatible types in assignment")
        raise SystemExit(1)

    monkeypatch.setattr(mypyc_build, "mypycify", failing)
    setup = _setup_module()
    with pytest.warns(UserWarning, match="compiling with mypyc failed"):
        extensions, record = setup.native_extensions(  # type: ignore[attr-defined]
            ["marine_sim/world.py"], {})
    assert extensions == []
    assert record == {"failed": "mypyc: marine_sim/world.py:12: error: Incompatible types in "
                                "assignment"}
    assert "Incompatible types" in capsys.readouterr().err
    assert setup.native_extensions(["x.py"], {"BT_SEARCH_NATIVE": "0"}) == ([], None)  # type: ignore[attr-defined]
