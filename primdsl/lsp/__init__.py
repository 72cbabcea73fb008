"""`primdsl lsp`: a language server for `.prim` files (the Language Server Protocol over stdio).

The server (`primdsl.lsp.server`, on pygls: `pip install 'primdsl[lsp]'`) publishes the
diagnostics of `primdsl check` as a file is typed and answers hover, completion, go to
definition, references, highlights, rename, formatting (`primdsl fmt`), document symbols,
folding, semantic tokens and quick fixes. What it answers is computed in `primdsl.lsp.features` and
`primdsl.lsp.index` (no pygls there), from the public API: `primdsl.loads`, the
formatter, the primitive library and Table I. docs/editor.md sets it up in VS Code,
Neovim and Emacs.
"""
from __future__ import annotations

import sys
from typing import Sequence

INSTALL_HINT = "primdsl lsp: the language server needs pygls: pip install 'primdsl[lsp]'"


def main(argv: Sequence[str] | None = None) -> int:
    """Run the server on stdin/stdout until the client says exit; 2 without pygls."""
    import argparse

    p = argparse.ArgumentParser(prog="primdsl lsp", description="Serve the Language Server Protocol over stdio.")
    p.add_argument("--stdio", action="store_true", help="accepted for clients that pass it; stdio is the only transport")
    p.parse_args(list(argv) if argv is not None else [])
    try:
        from .server import serve
    except ImportError as exc:
        if (exc.name or "").split(".")[0] not in ("pygls", "lsprotocol", "cattrs", "attrs", "attr"):
            raise
        print(INSTALL_HINT, file=sys.stderr)
        return 2
    serve()
    return 0
