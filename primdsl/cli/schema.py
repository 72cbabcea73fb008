"""`primdsl schema [--of ir|program]`: the JSON Schema of the IR or of compiled programs."""
from __future__ import annotations

import json

from .common import EXIT_OK


def configure(s) -> None:
    s.add_argument("--of", choices=("ir", "program"), default="ir")
    s.set_defaults(func=run)


def run(args) -> int:
    from primdsl import api

    print(json.dumps(api.schema(args.of), indent=2))
    return EXIT_OK
