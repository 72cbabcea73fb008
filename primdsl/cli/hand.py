"""`primdsl hand import MODEL.xml [--root BODY] [-o PROFILE.toml]`: hand profiles from MuJoCo models."""
from __future__ import annotations

from pathlib import Path

from .common import usage


def configure(h) -> None:
    hs = h.add_subparsers(dest="hand_command", metavar="COMMAND")
    imp = hs.add_parser("import", help="derive a hand profile (TOML) from a MuJoCo MJCF model")
    imp.add_argument("model", metavar="MODEL.xml")
    imp.add_argument("--root", metavar="BODY", help="import the subtree below this body (one hand of a robot)")
    imp.add_argument("-o", "--output", metavar="PROFILE.toml",
                     help="write the profile here (atomically; a directory: DIR/NAME.toml)")
    imp.set_defaults(func=run_import)
    h.set_defaults(func=lambda args: usage(h))


def run_import(args) -> int:
    from primdsl.hands import hand_import_main

    return hand_import_main(args.model, Path(args.output) if args.output else None, root=args.root)
