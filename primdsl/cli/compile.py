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
    k.add_argument("--tip-sensors", action="store_true", help="with an MJCF hand: fingertip force sensors added in "
                   "simulation count (as primdsl run --tip-sensors)")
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
    hand = args.hand
    model = hand is not None and str(hand).lower().endswith((".xml", ".mjcf"))
    if model:  # an MJCF hand as the articulated simulation offers it (arm, added sensors)
        from primdsl.hands import ProfileError
        from primdsl.sim.articulated.simulated import simulated_profile
        from primdsl.sim.hands import load_hand

        try:
            hand = simulated_profile(load_hand(hand), tip_sensors=args.tip_sensors)
        except (ProfileError, OSError):
            pass  # lower_document reports it
    program, diags = api.lower_document(doc, hand=hand)
    if model and program is not None and not any(d.is_error for d in diags):
        from primdsl.sim.articulated.reachability import check

        diags = [*diags, *check(doc, args.hand, tip_sensors=args.tip_sensors)]
    if diags:
        print(api.render(diags, doc.sources), file=sys.stderr)
    if program is None or any(d.is_error for d in diags):
        return EXIT_ERRORS
    if args.emit == "program":
        print(api.program_json(program) if args.format == "json" else api.program_text(program))
    else:  # table
        print(api.program_tables(program))
    return EXIT_OK
