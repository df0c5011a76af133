"""The shipped scenario files (``marine.yaml``, ``multiplication.yaml`` and the rest), one
copy, here at the top of the checkout and installed as the package ``bt_search.scenarios``
(setup.py's ``package_dir``), so :mod:`bt_search.io.scenario_files` finds each by its name
(``bt-search learn marine``) from any folder, in an editable install and from a wheel.
Every ``.yaml`` file here is found by its name; nothing registers it."""
