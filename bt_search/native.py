"""Which code runs: the compiled build of the hot modules, or their pure-Python source.

The install compiles the simulator's per-tick modules and the fast runtime with mypyc
(``setup.py``) into extensions beside their ``.py`` files, and records in ``_native.json``
which modules it compiled and a SHA-256 of each one's own ``.py`` (a module they import but
do not compile runs as Python, edited or not, so it is no part of the build).
Python imports an extension before a ``.py`` of the same name, so an edited source would
silently lose to the build of its old text. :func:`activate` (run when this module is first
imported, which ``bt_search`` and ``marine_sim`` do before anything else) therefore checks
the recorded sources and chooses:

- **compiled** when every compiled module's recorded source is unchanged;
- **pure** when one changed (a warning names it and says how to rebuild), when the
  environment variable ``BT_SEARCH_NATIVE`` is ``0``, or when nothing was compiled. A finder
  first on ``sys.meta_path`` then loads each module of the two packages from its ``.py``,
  whatever extension lies beside it: all or nothing, since compiled modules call each other
  natively and must never meet a source twin.

Compiled classes differ from Python ones in one way the code relies on: a native class copies
(``copy.deepcopy``) only when it allows interpreted subclasses, so the classes a
:class:`~marine_sim.world.World` holds carry ``@mypyc_attr(allow_interpreted_subclasses=True)``
(in pure Python the decorator does nothing). Plain ``serializable=True`` would not do: with it
mypy 2.4's build skips ``__init__`` when the class is called from interpreted code
(mypyc/mypyc#979).
"""

from __future__ import annotations

import hashlib
import importlib.abc
import importlib.machinery
import importlib.util
import json
import os
import sys
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import ModuleType

__all__ = ["MODE", "SourceFinder", "activate", "choose", "describe", "stale"]

ROOT = Path(__file__).resolve().parent.parent
"""The folder holding the ``bt_search`` and ``marine_sim`` packages (and the extensions)."""
MANIFEST = Path(__file__).with_name("_native.json")
PACKAGES = ("bt_search", "marine_sim")

MODE = "pure"
"""``"compiled"`` or ``"pure"``: what :func:`activate` chose for this process."""


class SourceFinder(importlib.abc.MetaPathFinder):
    """Finds each module of ``packages`` as its ``.py`` source, never as an extension."""

    def __init__(self, packages: Sequence[str]) -> None:
        self.packages = tuple(packages)

    def find_spec(self, fullname: str, path: Sequence[str] | None,
                  target: ModuleType | None = None) -> importlib.machinery.ModuleSpec | None:
        if path is None or fullname.split(".")[0] not in self.packages:
            return None  # top-level names (the packages themselves are never compiled)
        leaf = fullname.rpartition(".")[2]
        for folder in path:
            source = Path(folder) / f"{leaf}.py"
            if source.is_file():
                return importlib.util.spec_from_file_location(fullname, source)
        return None  # a subpackage, or not ours: the normal finders decide


def stale(root: Path, manifest: dict[str, object]) -> list[str]:
    """What keeps the build recorded in ``manifest`` from running under ``root``, one line
    each: a source file (path relative to ``root``) changed or gone since the build, or a
    compiled module's extension missing. Empty when the build is current."""
    if "failed" in manifest:
        return [f"the install could not compile ({manifest['failed']})"]
    recorded, compiled = manifest.get("sources"), manifest.get("compiled")
    if not isinstance(recorded, dict) or not isinstance(compiled, list):
        return [f"{MANIFEST.name} is not a build record"]
    out = []
    for rel, digest in recorded.items():
        path = root / rel
        if not path.is_file():
            out.append(f"{rel} is gone since the build")
        elif hashlib.sha256(path.read_bytes()).hexdigest() != digest:
            out.append(f"{rel} changed since the build")
    for name in compiled:
        base = root.joinpath(*str(name).split("."))
        if not any(base.with_name(base.name + s).is_file()
                   for s in importlib.machinery.EXTENSION_SUFFIXES):
            out.append(f"the extension of {name} is missing")
    return out


def choose(root: Path, manifest: Path, environ: Mapping[str, str]) -> tuple[str, str | None]:
    """``("compiled", None)`` when the build recorded in ``manifest`` is current under
    ``root`` and ``environ`` does not set ``BT_SEARCH_NATIVE=0``; else ``("pure", why)``,
    ``why`` the warning to give (None when there is nothing to warn of: asked for, or
    nothing compiled)."""
    if environ.get("BT_SEARCH_NATIVE", "1") == "0" or not manifest.is_file():
        return "pure", None
    try:
        record = json.loads(manifest.read_text())
    except (OSError, ValueError):
        record = None
    changed = stale(root, record if isinstance(record, dict) else {})
    if not changed:
        return "compiled", None
    more = f" (and {len(changed) - 1} more)" if len(changed) > 1 else ""
    fix = ("with a C compiler, installing again compiles it; BT_SEARCH_NATIVE=0 runs the "
           "source without this warning") if isinstance(record, dict) and "failed" in record \
        else "`pip install -e .` in the checkout recompiles"
    return "pure", f"{changed[0]}{more}: running the pure-Python source (slower); {fix}"


_chosen = False


def describe() -> str:
    """What runs, for reports: ``"compiled (mypyc 2.4.1)"`` (the compiler from the build
    record, read here: only reports ask) or ``"pure"``."""
    if MODE != "compiled":
        return "pure"
    return f"compiled (mypyc {json.loads(MANIFEST.read_text()).get('mypyc')})"


def activate() -> str:
    """Choose the compiled build or the source for this process (:func:`choose`); returns
    and records the choice in :data:`MODE`. Only the first call chooses."""
    global MODE, _chosen
    if not _chosen:
        _chosen = True
        MODE, why = choose(ROOT, MANIFEST, os.environ)
        if why is not None:
            warnings.warn(why, RuntimeWarning, stacklevel=1)
        if MODE == "pure":
            sys.meta_path.insert(0, SourceFinder(PACKAGES))
    return MODE

activate()
