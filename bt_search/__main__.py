"""``python -m bt_search``: the command line."""

import sys

from bt_search.cli import main

sys.exit(main())
