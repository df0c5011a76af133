"""The marine scenario files (``marine.yaml`` and its variants): package data, registered
with bt_search through the ``bt_search.scenarios`` entry point, so ``bt-search learn marine``
finds them from any folder. Every ``.yaml`` file here is found by its name."""
