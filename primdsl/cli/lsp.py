"""`primdsl lsp [--stdio]`: the language server for editors, over stdin/stdout (primdsl.lsp)."""
from __future__ import annotations


def configure(s) -> None:
    s.add_argument("--stdio", action="store_true", help="accepted for clients that pass it; stdio is the only transport")
    s.set_defaults(func=run)


def run(args) -> int:
    from primdsl.lsp import main

    return main(["--stdio"] if args.stdio else [])
