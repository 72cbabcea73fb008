"""`primdsl fmt FILE... [--check]`: rewrite task files in the canonical layout, atomically."""
from __future__ import annotations

import sys

from .common import EXIT_ERRORS, EXIT_OK


def configure(f) -> None:
    f.add_argument("files", nargs="+", metavar="FILE")
    f.add_argument("--check", action="store_true", help="change nothing; exit 1 if a file would change")
    f.set_defaults(func=run)


def run(args) -> int:
    from primdsl.api import format_file

    status = EXIT_OK
    for f in args.files:
        result = format_file(f, check_only=args.check)
        if result.diagnostics:
            print(result.render(), file=sys.stderr)
        if result.refused:
            print(f"{f}: not formatted: {result.refused}", file=sys.stderr)
            status = EXIT_ERRORS
        elif result.changed:
            if args.check:
                print(f"would reformat {f}")
                status = EXIT_ERRORS
            else:
                print(f"formatted {f}")
    return status
