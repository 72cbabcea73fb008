"""`primdsl dryrun FILE [--story S]`: step the program with no physics, following a sensor story."""
from __future__ import annotations

import json
import sys

from .common import EXIT_ERRORS, EXIT_OK, add_set


def configure(d) -> None:
    d.add_argument("file", metavar="FILE")
    d.add_argument("--story", metavar="STORY", help="a story TOML file, or a name in tasks/stories/<task>/ "
                   "(default: reach the goal)")
    d.add_argument("--format", choices=("text", "json"), default="text")
    d.add_argument("--expect-failure", action="store_true", help="exit 0 even when the story ends in a failure state")
    add_set(d)
    d.set_defaults(func=run)


def run(args) -> int:
    from primdsl import api
    from primdsl.runtime import StoryError

    doc = api.load(args.file, overrides=args.set)
    if not doc.ok:
        print(doc.render(), file=sys.stderr)
        return EXIT_ERRORS
    try:
        result, diags = api.dry_run(doc, args.story)
    except StoryError as exc:  # every problem of the story file, located
        print(exc, file=sys.stderr)
        return EXIT_ERRORS
    if diags:
        print(api.render(diags, doc.sources), file=sys.stderr)
    if result is None:
        return EXIT_ERRORS
    if args.format == "json":
        print(json.dumps(result.to_dict(), indent=2))
    else:
        print(result.text())
    return EXIT_OK if result.result.success or args.expect_failure else EXIT_ERRORS
