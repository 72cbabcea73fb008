"""`primdsl check FILE... [--state 'NAME: EXPR'...]`: every diagnostic of every file."""
from __future__ import annotations

import sys

from .common import EXIT_ERRORS, EXIT_OK, EXIT_USAGE, print_diagnostics


def configure(c) -> None:
    c.add_argument("files", nargs="*", metavar="FILE")
    c.add_argument("--state", action="append", default=[], metavar="'NAME: EXPR'",
                   help="an action state to check, e.g. 'C: Press1(f1), Support2(env)/Search3(f2)' (repeatable)")
    c.add_argument("--format", choices=("text", "json"), default="text")
    c.add_argument("-q", "--quiet", action="store_true", help="print nothing when all is well")
    c.set_defaults(func=run)


def _summary(docs, errors: int) -> None:
    warnings = sum(len(d.warnings) for d in docs)
    files = len(docs)
    if errors:
        sys.stdout.flush()  # the diagnostics (stdout) come before the count (stderr)
        print(f"{errors} error{'s' if errors != 1 else ''}, {warnings} warning{'s' if warnings != 1 else ''} "
              f"in {files} file{'s' if files != 1 else ''}", file=sys.stderr)


def run(args) -> int:
    from primdsl.api import check_states, load

    if not args.files and not args.state:
        print("primdsl check: give task files or --state 'NAME: EXPRESSION'", file=sys.stderr)
        return EXIT_USAGE
    docs = [load(f) for f in args.files]
    if args.state:
        docs.append(check_states(args.state))
    errors = print_diagnostics(docs, args.format)
    if args.format == "text":
        _summary(docs, errors)
        if not errors and not args.quiet:
            n = len(docs)
            print(f"ok: {n} file{'s' if n != 1 else ''} checked" if args.files else "ok")
    return EXIT_ERRORS if errors else EXIT_OK
