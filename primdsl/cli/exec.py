"""`primdsl exec FILE --backend NAME [--option KEY=VALUE]...`: run a task's program once on a
backend of the registry (`primdsl.runtime.backends`): a real hand's driver that its package
registers, or ``scripted``."""
from __future__ import annotations

import json
import sys

from .common import EXIT_ERRORS, EXIT_OK, EXIT_USAGE


def configure(e) -> None:
    e.add_argument("file", metavar="FILE")
    e.add_argument("--backend", default="scripted", metavar="NAME",
                   help="a registered backend (default: scripted); --list-backends shows them")
    e.add_argument("--option", action="append", default=[], metavar="KEY=VALUE",
                   help="an option of the backend's factory (repeatable), e.g. story=tasks/stories/x.toml")
    e.add_argument("--list-backends", action="store_true", help="list the registered backends and exit")
    e.add_argument("--max-time", type=float, default=600.0, metavar="SEC", help="stop after SEC of backend time")
    e.add_argument("--format", choices=("text", "json"), default="text")
    e.set_defaults(func=run)


def _options(pairs: list[str]) -> dict[str, str] | None:
    out: dict[str, str] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.isidentifier():
            print(f"primdsl exec: --option {pair!r}: give KEY=VALUE", file=sys.stderr)
            return None
        out[key] = value
    return out


def run(args) -> int:
    from primdsl import api
    from primdsl.registry import RegistryError
    from primdsl.runtime import BACKENDS, StoryError, make_backend, run_program

    if args.list_backends:
        for name in BACKENDS.names():
            print(f"{name}  ({BACKENDS.origin(name)})")
        return EXIT_OK
    options = _options(args.option)
    if options is None:
        return EXIT_USAGE
    doc = api.load(args.file)
    if not doc.ok:
        print(doc.render(), file=sys.stderr)
        return EXIT_ERRORS
    program, diags = api.lower_document(doc)
    if diags:
        print(api.render(diags, doc.sources), file=sys.stderr)
    if program is None:
        return EXIT_ERRORS
    try:
        backend = make_backend(args.backend, program, **options)
    except RegistryError as exc:
        print(f"primdsl exec: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except (TypeError, ValueError, StoryError) as exc:
        print(f"primdsl exec: backend {args.backend!r}: {exc}", file=sys.stderr)
        return EXIT_USAGE
    result = run_program(program, backend, max_time=args.max_time)
    if args.format == "json":
        print(json.dumps({"task": program.task, "backend": args.backend, **result.to_dict()}, indent=2))
    else:
        for t in result.transitions:
            print(f"{t.time:8.3f} s  {t.source} -> {t.target}  ({t.reason})")
        outcome = "reached the goal" if result.success else f"ended in failure '{result.failure}' at {result.state}"
        print(f"{program.task} on {args.backend}: {outcome} after {result.time:.3f} s"
              + (f": {result.message}" if result.message else ""))
    return EXIT_OK if result.success else EXIT_ERRORS
