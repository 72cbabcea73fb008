"""CLI of the analysis: `primdsl report`, `primdsl graph`, `primdsl hand import`.

`register(sub)` adds the three commands to the `primdsl` argument parser. Exit codes as
in `primdsl.cli`: 0 done, 1 the task or a hand profile has errors (the diagnostics or the
profile's `file:line:` messages are printed, never a traceback), 2 usage.

Nothing here imports mujoco, numpy or matplotlib, except `--hand MODEL.xml` and
`hand import`, which import the MJCF model (and so mujoco) when they run.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Callable

EXIT_OK, EXIT_ERRORS, EXIT_USAGE = 0, 1, 2
REPORT_FORMATS = ("text", "md", "html", "json")
GRAPH_FORMATS = ("dot", "mermaid", "svg")


def register(sub) -> None:
    """Add `report`, `graph` and `hand` to the subparsers `sub` of the primdsl CLI."""
    r = sub.add_parser("report", help="Table I, hand requirements and feasibility of a task")
    r.add_argument("file", nargs="?", metavar="FILE")
    r.add_argument("--state", action="append", default=[], metavar="'NAME: EXPR'",
                   help="an action state to analyse instead of a file (repeatable), as in 'check'")
    r.add_argument("--hand", action="append", default=[], metavar="PROFILE.toml|MODEL.xml|NAME",
                   help="a hand profile or MuJoCo model to check the task against (repeatable)")
    r.add_argument("--all-hands", action="store_true", help="check against every shipped hand profile "
                   "(the default for --format html when no --hand is given)")
    r.add_argument("--format", choices=REPORT_FORMATS, default="text")
    r.add_argument("-o", "--output", metavar="PATH", help="write the report here instead of to stdout")
    r.set_defaults(func=cmd_report)

    g = sub.add_parser("graph", help="the task's action-state graph as DOT, Mermaid or SVG")
    g.add_argument("file", metavar="FILE")
    g.add_argument("--format", choices=GRAPH_FORMATS, default="dot")
    g.add_argument("--program", action="store_true", help="the compiled program's state machine (Michelman's Fig. 5) "
                   "instead of the task's action states (Fig. 3)")
    g.add_argument("-o", "--output", metavar="PATH", help="write the graph here instead of to stdout")
    g.set_defaults(func=cmd_graph)

    h = sub.add_parser("hand", help="hand profiles")
    hs = h.add_subparsers(dest="hand_command", metavar="COMMAND")
    imp = hs.add_parser("import", help="derive a hand profile (TOML) from a MuJoCo MJCF model")
    imp.add_argument("model", metavar="MODEL.xml")
    imp.add_argument("-o", "--output", metavar="PROFILE.toml", help="write the profile here (atomically)")
    imp.set_defaults(func=cmd_hand_import)
    h.set_defaults(func=lambda args: _usage(h))


def _usage(parser: argparse.ArgumentParser) -> int:
    parser.print_help(sys.stderr)
    return EXIT_USAGE


# ------------------------------------------------------------------ report


def load_hands(paths: list[str], all_hands: bool) -> tuple[list, list[str]]:
    """(profiles, problems): `--hand` files (TOML profiles or MJCF models), shipped profile
    names (`fig6_minimal`) and `--all-hands`."""
    from primdsl.hands import ProfileError, load_profiles

    profiles: list = []
    problems: list[str] = []
    if all_hands:
        try:
            profiles += list(load_profiles().values())
        except ProfileError as error:
            problems += error.messages
    from .matching import resolve_hand

    for path in paths:
        try:
            profiles.append(resolve_hand(path))  # a TOML profile, an MJCF model or a shipped name
        except ProfileError as error:
            problems += error.messages
    return profiles, problems


def _load_task(args, out=None):
    """The checked document of FILE or of --state, or None after printing why."""
    from primdsl import api

    out = out or sys.stderr
    if args.file and getattr(args, "state", None):
        print(f"primdsl {args.command}: give FILE or --state, not both", file=out)
        return None, EXIT_USAGE
    if getattr(args, "state", None):
        doc = api.check_states(args.state)
    elif args.file:
        doc = api.load(args.file)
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


def cmd_report(args) -> int:
    from primdsl.analysis.reports import report

    doc, status = _load_task(args)
    if doc is None:
        return status
    profiles, problems = load_hands(args.hand, args.all_hands or (args.format == "html" and not args.hand))
    if problems:
        for message in problems:
            print(message, file=sys.stderr)
        return EXIT_ERRORS
    return _emit(report(doc, profiles).render(args.format), args.output)


# ------------------------------------------------------------------ graph

#: where a graph comes from: name -> function of a checked document. `--program` (the
#: compiled program's state machine) can be added here; the writers take any `Graph`.
GRAPH_SOURCES: dict[str, Callable] = {}


def _task_graph(doc):
    from primdsl.analysis.graph import task_graph

    return task_graph(doc)


GRAPH_SOURCES["task"] = _task_graph


def _program_graph(doc):
    from primdsl import api
    from primdsl.lower.render import program_graph

    program, _ = api.lower_document(doc)
    return program_graph(program)


GRAPH_SOURCES["program"] = _program_graph


def render_graph(graph, fmt: str) -> str:
    from primdsl.analysis.graph import to_dot, to_mermaid

    if fmt == "svg":
        from primdsl.analysis.svg import to_svg

        return to_svg(graph)
    return to_dot(graph) if fmt == "dot" else to_mermaid(graph)


def cmd_graph(args, source: str | None = None) -> int:
    doc, status = _load_task(args)
    if doc is None:
        return status
    source = source or ("program" if getattr(args, "program", False) else "task")
    return _emit(render_graph(GRAPH_SOURCES[source](doc), args.format), args.output)


# ------------------------------------------------------------------ hand import


def cmd_hand_import(args) -> int:
    from primdsl.hands import hand_import_main

    return hand_import_main(args.model, Path(args.output) if args.output else None)


# ------------------------------------------------------------------ output


def _emit(text: str, output: str | None) -> int:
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
