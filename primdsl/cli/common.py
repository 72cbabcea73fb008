"""What every command shares: exit codes, the argument parser class, printing diagnostics,
loading the task a command works on, and writing an output file atomically."""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

#: the exit codes of every command
EXIT_OK = 0  # done; every trial succeeded
EXIT_ERRORS = 1  # the input has errors, `fmt --check` would change a file, a trial failed, a hand cannot do it
EXIT_USAGE = 2  # a usage error or a missing optional extra
EXIT_INTERNAL = 3  # a bug of primdsl's (one line; PRIMDSL_DEBUG=1 shows the traceback)
EXIT_INTERRUPTED = 130  # Ctrl-C


class Formatter(argparse.HelpFormatter):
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


class Parser(argparse.ArgumentParser):
    """An ArgumentParser (and its subcommands' parsers) with `Formatter`."""

    def __init__(self, *a, **kw) -> None:
        kw.setdefault("formatter_class", Formatter)
        super().__init__(*a, **kw)


def usage(parser: argparse.ArgumentParser) -> int:
    parser.print_help(sys.stderr)
    return EXIT_USAGE


def print_diagnostics(docs, fmt: str, out=None) -> int:
    """Print every diagnostic of every document; returns the number of errors."""
    out = out or sys.stdout
    errors = sum(len(d.errors) for d in docs)
    if fmt == "json":
        payload = {
            "files": [{"path": d.path, "ok": d.ok, "diagnostics": [x.to_dict() for x in d.diagnostics]} for d in docs],
            "errors": errors,
            "warnings": sum(len(d.warnings) for d in docs),
        }
        import json

        print(json.dumps(payload, indent=2), file=out)
        return errors
    for d in docs:
        if d.diagnostics:
            print(d.render(), file=out)
    return errors


def load_task(args, out=None):
    """(document, status): the checked document of `args.file` or of `--state`, or
    (None, exit status) after printing why."""
    from primdsl import api

    out = out or sys.stderr
    states = getattr(args, "state", None)
    if args.file and states:
        print(f"primdsl {args.command}: give FILE or --state, not both", file=out)
        return None, EXIT_USAGE
    overrides = getattr(args, "set", None) or []
    if states and overrides:
        print(f"primdsl {args.command}: --set needs a task file, not --state", file=out)
        return None, EXIT_USAGE
    if states:
        doc = api.check_states(states)
    elif args.file:
        doc = api.load(args.file, overrides=overrides)
    else:
        print(f"primdsl {args.command}: give a task file or --state 'NAME: EXPRESSION'", file=out)
        return None, EXIT_USAGE
    if not doc.ok:
        if doc.diagnostics:
            print(doc.render(), file=out)
        return None, EXIT_ERRORS
    if doc.warnings:
        print(doc.render(), file=out)
    return doc, EXIT_OK


def add_set(parser: argparse.ArgumentParser) -> None:
    """The ``--set NAME=VALUE`` option (repeatable): a task parameter's value, as in the file."""
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="override a task parameter, e.g. --set 'f_grasp=8 N' (repeatable; checked like the file)")


def emit(text: str, output: str | None) -> int:
    """Write `text` to stdout, or to the file `output` atomically (one-line error on failure)."""
    if output is None:
        sys.stdout.write(text)
        return EXIT_OK
    path = Path(output)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    except OSError as error:
        print(f"{output}: cannot write: {error.strerror or error}", file=sys.stderr)
        try:
            tmp.unlink()
        except OSError:
            pass
        return EXIT_ERRORS
    return EXIT_OK


def missing_extra(what: str, extra: str, module: str) -> int:
    """The one-line hint for an optional extra that is not installed; returns EXIT_USAGE."""
    print(f"primdsl: {what} needs {module}, which is not installed: pip install 'primdsl[{extra}]'", file=sys.stderr)
    return EXIT_USAGE
