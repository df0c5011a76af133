"""The build: the simulator's per-tick modules and the fast runtime compiled with mypyc.

mypyc compiles the typed source as it is (no second copy of any rule) into C extensions that
sit beside the ``.py`` files; episodes are bit for bit those of the source (the tests run both,
see ``tests/bt_search/test_native.py``). Besides the extensions the build writes
``bt_search/_native.json``: the compiled modules and a SHA-256 of every source file they were
compiled from (the modules and the project modules they import). :mod:`bt_search.native`
reads it at import and runs the pure-Python source instead, with a warning, when a source
changed since (an editable install's ``.py`` edited without ``pip install -e .`` again).

``BT_SEARCH_NATIVE=0 pip install .`` installs without compiling; without a working C compiler
the install goes on pure too, and says so at each run (:class:`BuildExt`);
``BT_SEARCH_NATIVE=0`` at run time loads the source even where the extensions are built.
"""

from __future__ import annotations

import ast
import hashlib
import json
import os
from pathlib import Path

from setuptools import find_packages, setup
from setuptools.command.build_ext import build_ext
from setuptools.errors import CCompilerError, ExecError, PlatformError

ROOT = Path(__file__).resolve().parent
COMPILED = [
    "marine_sim/dynamics/body.py", "marine_sim/dynamics/chipmunk.py",
    "marine_sim/dynamics/current.py", "marine_sim/dynamics/navigation.py",
    "marine_sim/dynamics/streams.py", "marine_sim/dynamics/vehicle.py",
    "marine_sim/map/entities.py", "marine_sim/map/roadmap.py", "marine_sim/map/sweep.py",
    "marine_sim/map/visits.py",
    "marine_sim/sensing/believed.py", "marine_sim/sensing/contacts.py",
    "marine_sim/sensing/firelog.py",
    "marine_sim/sensing/prior.py", "marine_sim/sensing/sidescan.py",
    "marine_sim/sensing/sonar.py", "marine_sim/sensing/swath.py",
    "marine_sim/world.py", "marine_sim/episode.py",
    "marine_sim/behaviours/actions.py", "marine_sim/behaviours/conditions.py",
    "marine_sim/behaviours/explore.py",
    "bt_search/runtime/fast.py",
]
MANIFEST = ROOT / "bt_search" / "_native.json"
PACKAGES = ("bt_search", "marine_sim")


def _module_file(name: str) -> Path | None:
    base = ROOT.joinpath(*name.split("."))
    for p in (base.with_suffix(".py"), base / "__init__.py"):
        if p.is_file():
            return p
    return None


def _imports(path: Path) -> set[str]:
    """The project modules ``path`` imports, but the two packages' own ``__init__`` (façades
    of re-exports, from which nothing compiled takes a type or a constant)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        names: list[str] = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        found.update(n for n in names if n.split(".")[0] in PACKAGES and n not in PACKAGES)
    return found


def sources(compiled: list[str]) -> dict[str, str]:
    """SHA-256 of each compiled file and of every project file they import, transitively."""
    todo = [ROOT / c for c in compiled]
    seen: dict[str, str] = {}
    while todo:
        path = todo.pop()
        rel = path.relative_to(ROOT).as_posix()
        if rel in seen:
            continue
        seen[rel] = hashlib.sha256(path.read_bytes()).hexdigest()
        todo += [p for n in _imports(path) if (p := _module_file(n)) is not None]
    return dict(sorted(seen.items()))


class BuildExt(build_ext):
    """Builds the extensions; when the C compiler fails (none installed, say) the install
    goes on with the pure-Python source, and the build record says why instead, so that
    :mod:`bt_search.native` warns of it at each run (``BT_SEARCH_NATIVE=0`` silences it)."""

    def run(self) -> None:
        try:
            super().run()
        except (CCompilerError, ExecError, PlatformError, OSError) as e:
            why = f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else 'no message'}"
            why = why if len(why) <= 120 else why[:119] + "…"  # a compile error holds the command
            copy = Path(self.build_lib) / MANIFEST.relative_to(ROOT)  # build_py ran first
            for record in {MANIFEST, *([copy] if copy.exists() else [])}:
                record.write_text(json.dumps({"failed": why}) + "\n")
            self.warn(f"compiling with mypyc failed ({why}): installing the pure-Python source")


ext_modules = []
if os.environ.get("BT_SEARCH_NATIVE", "1") != "0":
    from mypy.version import __version__ as mypyc_version
    from mypyc.build import mypycify

    ext_modules = mypycify(
        ["--ignore-missing-imports", "--no-warn-unused-ignores",
         "--disable-error-code=no-redef", *COMPILED],
        opt_level="3", group_name="bt_search_native")
    modules = [c.removesuffix(".py").replace("/", ".") for c in COMPILED]
    MANIFEST.write_text(json.dumps({"mypyc": mypyc_version, "compiled": modules,
                                    "sources": sources(COMPILED)},
                                   indent=1) + "\n")
elif MANIFEST.exists():
    MANIFEST.unlink()  # a pure install: extensions left in the tree are not loaded

# The packages, and the shipped scenario files: the top-level folder scenarios/ is the package
# bt_search.scenarios (bt_search.io.scenario_files finds them by name, from any folder).
PACKAGES_FOUND = [*find_packages(include=["bt_search*", "marine_sim*"]), "bt_search.scenarios"]
setup(packages=PACKAGES_FOUND, package_dir={"bt_search.scenarios": "scenarios"},
      ext_modules=ext_modules, cmdclass={"build_ext": BuildExt})
