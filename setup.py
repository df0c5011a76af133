"""The build: the simulator's per-tick modules and the fast runtime compiled with mypyc.

mypyc compiles the typed source as it is (no second copy of any rule) into C extensions that
sit beside the ``.py`` files; episodes are bit for bit those of the source (the tests run both,
see ``tests/bt_search/test_native.py``). The build (never a mere import of this file) also
writes ``bt_search/_native.json``: the compiled modules and a SHA-256 of each one's own
``.py``. :mod:`bt_search.native` reads it at import and runs the pure-Python source instead,
with a warning, when one of those files changed since (an editable install's ``.py`` edited
without ``pip install -e .`` again). Only the compiled files count: a compiled module reaches
a module it imports but does not compile through Python, at run time, so an edit there (a
comment in ``bt_search/errors.py``, a new check in ``marine_sim/params``) runs as written
with the build kept. (mypyc would inline a ``Final`` constant of such a module, so none
may hold one that a compiled module imports: a test checks it.)

``BT_SEARCH_NATIVE=0 pip install .`` installs without compiling; when mypyc cannot compile
(a type error, say: it exits) or the C compiler fails (none installed, say) the install goes
on pure too, the build record says why, and :mod:`bt_search.native` says so at each run
(:func:`native_extensions`, :class:`BuildExt`); ``BT_SEARCH_NATIVE=0`` at run time loads the
source even where the extensions are built.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import sys
import warnings
from collections.abc import Mapping
from pathlib import Path

from setuptools import Extension, find_packages, setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py
from setuptools.errors import CCompilerError, ExecError, PlatformError

ROOT = Path(__file__).resolve().parent
COMPILED = [
    "marine_sim/dynamics/body.py", "marine_sim/dynamics/chipmunk.py",
    "marine_sim/dynamics/current.py", "marine_sim/dynamics/navigation.py",
    "marine_sim/dynamics/seeding.py", "marine_sim/dynamics/streams.py",
    "marine_sim/dynamics/vehicle.py",
    "marine_sim/map/connect.py", "marine_sim/map/entities.py", "marine_sim/map/roadmap.py",
    "marine_sim/map/sweep.py", "marine_sim/map/visits.py",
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


def sources(compiled: list[str]) -> dict[str, str]:
    """SHA-256 of each compiled module's own file (the build's record of what it compiled)."""
    return {c: hashlib.sha256((ROOT / c).read_bytes()).hexdigest() for c in sorted(compiled)}


def _capped(why: str) -> str:
    return why if len(why) <= 120 else why[:119] + "…"  # a compile error holds the command


def native_extensions(compiled: list[str], environ: Mapping[str, str]
                      ) -> tuple[list[Extension], dict[str, object] | None]:
    """mypyc's extensions of ``compiled`` and the build record to write (None: a pure
    install, no record); when mypyc fails (it prints its errors and exits, as on a type
    error) or is missing, no extensions and a record of why, like a failed C compiler."""
    if environ.get("BT_SEARCH_NATIVE", "1") == "0":
        return [], None
    out = io.StringIO()
    try:
        from mypy.version import __version__ as mypyc_version
        from mypyc.build import mypycify

        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
            extensions = mypycify(
                ["--ignore-missing-imports", "--no-warn-unused-ignores",
                 "--disable-error-code=no-redef", *compiled],
                opt_level="3", group_name="bt_search_native")
    except (SystemExit, Exception) as e:  # mypyc exits on a type error
        text = out.getvalue()
        sys.stderr.write(text)
        first = next((line for line in text.splitlines() if "error" in line), None)
        why = _capped(f"mypyc: {first or f'{type(e).__name__}: {e}'}")
        warnings.warn(f"compiling with mypyc failed ({why}): installing the pure-Python "
                      "source", stacklevel=2)
        return [], {"failed": why}
    sys.stdout.write(out.getvalue())
    modules = [c.removesuffix(".py").replace("/", ".") for c in compiled]
    return extensions, {"mypyc": mypyc_version, "compiled": modules,
                        "sources": sources(compiled)}


def write_record(record: dict[str, object] | None, *copies: Path) -> None:
    """Write the build record into the checkout and ``copies`` (a wheel's build folder),
    or, for a pure install (None), remove it: extensions left in the tree are not loaded."""
    for path in {MANIFEST, *copies}:
        if record is not None:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(record, indent=1) + "\n")
        elif path.exists():
            path.unlink()


class BuildPy(build_py):
    """Writes the build record before the package data (the record among it) is copied."""

    def run(self) -> None:
        write_record(RECORD)
        super().run()


class BuildExt(build_ext):
    """Builds the extensions; when the C compiler fails (none installed, say) the install
    goes on with the pure-Python source, and the build record says why instead, so that
    :mod:`bt_search.native` warns of it at each run (``BT_SEARCH_NATIVE=0`` silences it)."""

    def run(self) -> None:
        copy = Path(self.build_lib) / MANIFEST.relative_to(ROOT)  # build_py ran first
        copies = [copy] if copy.exists() else []
        try:
            super().run()
        except (CCompilerError, ExecError, PlatformError, OSError) as e:
            why = f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else 'no message'}"
            why = _capped(why)
            write_record({"failed": why}, *copies)
            self.warn(f"compiling with mypyc failed ({why}): installing the pure-Python source")
        else:
            write_record(RECORD, *copies)  # also after a bare `setup.py build_ext --inplace`


# The packages, and the shipped scenario files: the top-level folder scenarios/ is the package
# bt_search.scenarios (bt_search.io.scenario_files finds them by name, from any folder).
PACKAGES_FOUND = [*find_packages(include=["bt_search*", "marine_sim*"]), "bt_search.scenarios"]
RECORD: dict[str, object] | None = None
"""The build record :class:`BuildPy` and :class:`BuildExt` write (None: a pure install)."""
if __name__ == "__main__":  # as pip and setuptools run it; a test imports it to try the parts
    ext_modules, RECORD = native_extensions(COMPILED, os.environ)
    setup(packages=PACKAGES_FOUND, package_dir={"bt_search.scenarios": "scenarios"},
          ext_modules=ext_modules, cmdclass={"build_py": BuildPy, "build_ext": BuildExt})
