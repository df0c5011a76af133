"""The ``bt-search`` command line (also ``python -m bt_search``).

Exit status: 0 ok, 2 bad input (one line on stderr naming the file, key path or position
and what is allowed; no traceback, nothing written), 1 internal error, 130/143 when stopped
by SIGINT/SIGTERM (after writing the best tree and a checkpoint).
"""

from __future__ import annotations

import logging
import sys
from collections.abc import Sequence

from bt_search.cli.parser import build_parser
from bt_search.errors import BtSearchError, UserInputError

__all__ = ["build_parser", "main"]


def main(argv: Sequence[str] | None = None) -> int:
    logging.basicConfig(level=logging.WARNING, stream=sys.stderr,
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        args = build_parser().parse_args(argv)
        if args.verbose:
            logging.getLogger().setLevel(logging.INFO if args.verbose == 1 else logging.DEBUG)
        code: int = args.func(args)
        return code
    except UserInputError as e:
        sys.stderr.write(f"error: {e}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        return 130
    except BtSearchError as e:
        sys.stderr.write(f"error: {e}\n")
        return 1
    except BrokenPipeError:
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
