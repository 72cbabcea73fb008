"""Subcommands of the analysis, lowering and simulation layers, registered on the CLI."""
from __future__ import annotations

import json
import sys

from .analysis.cli import register as register_analysis


def cmd_dryrun(args) -> int:
    from . import api
    from .runtime import StoryError

    doc = api.load(args.file)
    if not doc.ok:
        print(doc.render(), file=sys.stderr)
        return 1
    try:
        run, diags = api.dry_run(doc, args.story)
    except StoryError as exc:
        print(f"primdsl dryrun: {exc}", file=sys.stderr)
        return 1
    if diags:
        print(api.render(diags, doc.sources), file=sys.stderr)
    if run is None:
        return 1
    if args.format == "json":
        print(json.dumps(run.to_dict(), indent=2))
    else:
        print(run.text())
    return 0 if run.result.success or args.expect_failure else 1


def cmd_lsp(args) -> int:
    from .lsp import main

    return main(["--stdio"] if args.stdio else [])


def register(sub) -> None:
    ls = sub.add_parser("lsp", help="serve the Language Server Protocol over stdio (editors; needs primdsl[lsp])")
    ls.add_argument("--stdio", action="store_true", help="accepted for clients that pass it; stdio is the only transport")
    ls.set_defaults(func=cmd_lsp)
    d = sub.add_parser("dryrun", help="step the program with no physics, following a sensor story")
    d.add_argument("file", metavar="FILE")
    d.add_argument("--story", metavar="STORY", help="a story TOML file, or a name in tasks/stories/<task>/ (default: reach the goal)")
    d.add_argument("--format", choices=("text", "json"), default="text")
    d.add_argument("--expect-failure", action="store_true", help="exit 0 even when the story ends in a failure state")
    d.set_defaults(func=cmd_dryrun)
    register_analysis(sub)
    from .sim.cli import register as register_run  # primdsl run (imports argparse only)
    register_run(sub)
