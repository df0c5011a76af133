"""Scenario files by name: the shipped ones and those other packages register.

A scenario argument is a path or a name. A path to an existing file is read as it is;
otherwise a bare name (no folder part, ``.yaml`` optional) is looked up as ``NAME.yaml`` in
the scenario folders: the shipped one, the checkout's top-level ``scenarios/`` (installed as
the package ``bt_search.scenarios``), then every package named by an entry point of the
group ``bt_search.scenarios`` (another distribution's folder of its own). Every ``.yaml``
file in those folders is found, so a file added to one needs no registration. The folders
are package data, so this works from any folder and from an installed wheel.
"""

from __future__ import annotations

import logging
import os
from importlib import resources
from importlib.metadata import entry_points

from bt_search.checks import did_you_mean
from bt_search.errors import ScenarioError
from bt_search.scenario.loader import Scenario, load_scenario

ENTRY_POINT_GROUP = "bt_search.scenarios"
BUILT_IN = "bt_search.scenarios"
SUFFIX = ".yaml"

log = logging.getLogger(__name__)


def scenario_packages() -> list[str]:
    """The packages holding scenario files: the shipped folder, then the registered ones."""
    found = [BUILT_IN]
    for ep in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
        if ep.value not in found:
            found.append(ep.value)
    return found


def shipped_scenarios() -> dict[str, str]:
    """Every scenario name (a file's name without ``.yaml``) with its file's path. When
    two packages ship the same name, the first package (in :func:`scenario_packages`
    order) keeps it."""
    out: dict[str, str] = {}
    for package in scenario_packages():
        try:
            folder = resources.files(package)
        except (ModuleNotFoundError, TypeError) as e:
            log.warning("scenario package %s (entry point group %s) cannot be read: %s",
                        package, ENTRY_POINT_GROUP, e)
            continue
        for item in sorted(folder.iterdir(), key=lambda t: t.name):
            if item.name.endswith(SUFFIX) and item.is_file():
                out.setdefault(item.name[:-len(SUFFIX)], str(item))
    return out


def scenario_path(arg: str | os.PathLike[str]) -> str:
    """The file a scenario argument names: ``arg`` itself when it is an existing path, or
    when it has a folder part; else the shipped scenario of that name. An unknown name is
    a one-line :class:`~bt_search.errors.ScenarioError` listing the names."""
    text = os.fspath(arg)
    if os.path.exists(text) or os.sep in text or (os.altsep and os.altsep in text):
        return text
    name = text[:-len(SUFFIX)] if text.endswith(SUFFIX) else text
    shipped = shipped_scenarios()
    if name in shipped:
        return shipped[name]
    raise ScenarioError(f"{text}: no such file, and no shipped scenario of that name"
                        f"{did_you_mean(name, shipped)}; the shipped scenarios: "
                        f"{', '.join(sorted(shipped)) or 'none'}")


def load_scenario_arg(arg: str | os.PathLike[str]) -> Scenario:
    """Load the scenario a path or name denotes (see :func:`scenario_path`). A missing path
    whose file name is a shipped scenario's says so (old paths such as
    ``scenarios/marine.yaml``)."""
    path = scenario_path(arg)
    if not os.path.exists(path):
        base = os.path.basename(path)
        shipped = shipped_scenarios()
        name = base[:-len(SUFFIX)] if base.endswith(SUFFIX) else base
        if name in shipped:
            raise ScenarioError(f"{path}: no such file; the shipped scenario {name!r} is "
                                f"{shipped[name]} (give its name: {name})")
    return load_scenario(path)


def scenario_label(path: str) -> str:
    """How an output records the scenario a run read from ``path``: the shipped scenario's
    name when ``path`` is that file (a name is the same on every machine; an installed
    package's path is not), else ``path`` as given."""
    real = os.path.realpath(path)
    for name, file in shipped_scenarios().items():
        if os.path.realpath(file) == real:
            return name
    return path
