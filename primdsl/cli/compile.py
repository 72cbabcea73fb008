"""`primdsl compile FILE [--emit ir|program|table] [--hand H]`: the IR, the program or its p/f tables."""
from __future__ import annotations

import sys

from .common import EXIT_ERRORS, EXIT_OK, add_set, print_diagnostics


def configure(k) -> None:
    k.add_argument("file", metavar="FILE")
    k.add_argument("--emit", choices=("ir", "program", "table"), default="program")
    k.add_argument("--format", choices=("text", "json"), default="json")
    k.add_argument("--hand", metavar="PROFILE", help="check the program against a hand: a profile (.toml), an MJCF "
                   "model (.xml) or a shipped profile's name")
    add_set(k)
    k.set_defaults(func=run)


def run(args) -> int:
    from primdsl import api

    doc = api.load(args.file, overrides=args.set)
    if not doc.ok:
        print_diagnostics([doc], "text", out=sys.stderr)
        return EXIT_ERRORS
    if doc.warnings:
        print(doc.render(), file=sys.stderr)
    if args.emit == "ir":
        from primdsl import ir

        print(ir.to_json(doc.task))
        return EXIT_OK
    program, diags = api.lower_document(doc, hand=args.hand)
    if diags:
        print(api.render(diags, doc.sources), file=sys.stderr)
    if program is None or any(d.is_error for d in diags):
        return EXIT_ERRORS
    if args.emit == "program":
        print(api.program_json(program) if args.format == "json" else api.program_text(program))
    else:  # table
        print(api.program_tables(program))
    return EXIT_OK
