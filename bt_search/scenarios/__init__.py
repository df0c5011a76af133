"""The scenario files bt_search ships (``multiplication.yaml``): package data, found by name
through :mod:`bt_search.io.scenario_files` (``bt-search learn multiplication``)."""
