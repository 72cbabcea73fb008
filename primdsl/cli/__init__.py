"""`primdsl`: argument parsing and rendering only; the work is done by the API.

Exit codes: 0 clean (warnings allowed), 1 errors (or `fmt --check` would change a
file), 2 usage. No input makes it print a traceback: an internal error prints one line
and exits 3 (set PRIMDSL_DEBUG=1 to see the traceback).
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Sequence

EXIT_OK, EXIT_ERRORS, EXIT_USAGE, EXIT_INTERNAL = 0, 1, 2, 3


def _print_diagnostics(docs, fmt: str, out=None) -> int:
    """Print every diagnostic of every document; returns the number of errors."""
    out = out or sys.stdout
    errors = sum(len(d.errors) for d in docs)
    if fmt == "json":
        payload = {
            "files": [{"path": d.path, "ok": d.ok, "diagnostics": [x.to_dict() for x in d.diagnostics]} for d in docs],
            "errors": errors,
            "warnings": sum(len(d.warnings) for d in docs),
        }
        print(json.dumps(payload, indent=2), file=out)
        return errors
    for d in docs:
        if d.diagnostics:
            print(d.render(), file=out)
    return errors


def _summary(docs, errors: int) -> None:
    warnings = sum(len(d.warnings) for d in docs)
    files = len(docs)
    if errors:
        sys.stdout.flush()  # the diagnostics (stdout) come before the count (stderr)
        print(f"{errors} error{'s' if errors != 1 else ''}, {warnings} warning{'s' if warnings != 1 else ''} in {files} file{'s' if files != 1 else ''}", file=sys.stderr)


def cmd_check(args) -> int:
    from .api import check_states, load

    if not args.files and not args.state:
        print("primdsl check: give task files or --state 'NAME: EXPRESSION'", file=sys.stderr)
        return EXIT_USAGE
    docs = [load(f) for f in args.files]
    if args.state:
        docs.append(check_states(args.state))
    errors = _print_diagnostics(docs, args.format)
    if args.format == "text":
        _summary(docs, errors)
        if not errors and not args.quiet:
            n = len(docs)
            print(f"ok: {n} file{'s' if n != 1 else ''} checked" if args.files else "ok")
    return EXIT_ERRORS if errors else EXIT_OK


def cmd_fmt(args) -> int:
    from .api import format_file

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


def cmd_compile(args) -> int:
    from . import api

    doc = api.load(args.file)
    if not doc.ok:
        _print_diagnostics([doc], "text", out=sys.stderr)
        return EXIT_ERRORS
    if doc.warnings:
        print(doc.render(), file=sys.stderr)
    if args.emit == "ir":
        from . import ir

        print(ir.to_json(doc.task))
        return EXIT_OK
    program, diags = api.lower_document(doc, hand=args.hand)
    if diags:
        print(api.render(diags, doc.sources), file=sys.stderr)
    if program is None or any(d.is_error for d in diags):
        return EXIT_ERRORS
    if args.emit == "program":
        if args.format == "json":
            print(api.program_json(program))
        else:
            print(api.program_text(program))
    else:  # table
        print(api.program_tables(program))
    return EXIT_OK


def cmd_schema(args) -> int:
    from . import api

    print(json.dumps(api.schema(args.of), indent=2))
    return EXIT_OK


class _Formatter(argparse.HelpFormatter):
    """argparse's help formatter, sized without importing shutil (3 ms on every command:
    argparse builds a formatter for each argument it is given)."""

    def __init__(self, prog: str, **kw) -> None:
        if kw.get("width") is None:
            try:
                columns = int(os.environ.get("COLUMNS", "0")) or os.get_terminal_size(sys.__stdout__.fileno()).columns
            except (AttributeError, ValueError, OSError):
                columns = 80
            kw["width"] = max(columns - 2, 20)
        super().__init__(prog, **kw)


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser (and its subcommands' parsers) with `_Formatter`."""

    def __init__(self, *a, **kw) -> None:
        kw.setdefault("formatter_class", _Formatter)
        super().__init__(*a, **kw)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="primdsl", description="Compile and run tasks written in primitive finger actions.")
    p.add_argument("--version", action="version", version=f"primdsl {_version()}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    c = sub.add_parser("check", help="check task files (or action states given with --state)")
    c.add_argument("files", nargs="*", metavar="FILE")
    c.add_argument("--state", action="append", default=[], metavar="'NAME: EXPR'",
                   help="an action state to check, e.g. 'C: Press1(f1), Support2(env)/Search3(f2)' (repeatable)")
    c.add_argument("--format", choices=("text", "json"), default="text")
    c.add_argument("-q", "--quiet", action="store_true", help="print nothing when all is well")
    c.set_defaults(func=cmd_check)

    f = sub.add_parser("fmt", help="rewrite task files in the canonical layout")
    f.add_argument("files", nargs="+", metavar="FILE")
    f.add_argument("--check", action="store_true", help="change nothing; exit 1 if a file would change")
    f.set_defaults(func=cmd_fmt)

    k = sub.add_parser("compile", help="print the IR, the program or its p/f tables")
    k.add_argument("file", metavar="FILE")
    k.add_argument("--emit", choices=("ir", "program", "table"), default="program")
    k.add_argument("--format", choices=("text", "json"), default="json")
    k.add_argument("--hand", metavar="PROFILE", help="check the program against a hand: a profile (.toml), an MJCF "
                   "model (.xml) or a shipped profile's name")
    k.set_defaults(func=cmd_compile)

    s = sub.add_parser("schema", help="print the JSON Schema of the IR or of programs")
    s.add_argument("--of", choices=("ir", "program"), default="ir")
    s.set_defaults(func=cmd_schema)

    _more_commands(sub)
    return p


def _more_commands(sub) -> None:
    """Commands of the analysis, lowering and simulation layers."""
    from . import cli_more

    cli_more.register(sub)


def _version() -> str:
    from . import __version__

    return __version__


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help()
        return EXIT_USAGE
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return EXIT_OK
    except Exception as exc:  # never a traceback for a user
        if os.environ.get("PRIMDSL_DEBUG"):
            raise
        print(f"primdsl: internal error: {type(exc).__name__}: {exc} (set PRIMDSL_DEBUG=1 for the traceback; please report it)", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
