"""`primdsl`, the command line: argument parsing and rendering only; the API does the work.

One module per command in this package, each with `HELP`, `configure(parser)` (its
arguments, and `func` to run) and the function that runs it; `COMMANDS` lists them. A
user's package adds a command through the entry point group ``primdsl.commands`` (a module
or object with the same `HELP` and `configure`). Only the command being run is imported,
so `primdsl check` pays for no other. Exit codes: `primdsl.cli.common`. `console` is the
`primdsl` program: `main`, and for a command of `BOUNDED` the process ends without
tearing the interpreter down.
"""
from __future__ import annotations

import gc
import os
import sys
from typing import Sequence

from .common import EXIT_ERRORS, EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE, Parser

__all__ = ["COMMANDS", "BOUNDED", "main", "console", "build_parser", "EXIT_OK", "EXIT_ERRORS", "EXIT_USAGE",
           "EXIT_INTERNAL", "EXIT_INTERRUPTED"]

#: command -> (module, one-line help); the help is here so that `primdsl --help` imports nothing
COMMANDS: dict[str, tuple[str, str]] = {
    "check": ("primdsl.cli.check", "check task files (or action states given with --state)"),
    "fmt": ("primdsl.cli.fmt", "rewrite task files in the canonical layout"),
    "compile": ("primdsl.cli.compile", "print the IR, the program or its p/f tables"),
    "schema": ("primdsl.cli.schema", "print the JSON Schema of the IR or of programs"),
    "dryrun": ("primdsl.cli.dryrun", "step the program with no physics, following a sensor story"),
    "exec": ("primdsl.cli.exec", "run the program once on a registered backend (a real hand's driver)"),
    "report": ("primdsl.cli.report", "Table I, hand requirements and feasibility of a task"),
    "graph": ("primdsl.cli.graph", "the task's action-state graph as DOT, Mermaid or SVG"),
    "hand": ("primdsl.cli.hand", "hand profiles"),
    "run": ("primdsl.cli.run", "run the compiled task on a hand profile in a MuJoCo scene (trials, verdicts)"),
    "sweep": ("primdsl.cli.sweep", "success over a grid of parameter values (each point over the same seeds)"),
    "tune": ("primdsl.cli.tune", "search parameter values for the most robust success (Optuna, extra [tune])"),
    "scene": ("primdsl.cli.scene", "the scenes of `primdsl run`: list them, write a new scene file, check one"),
    "lsp": ("primdsl.cli.lsp", "serve the Language Server Protocol over stdio, for editors (needs primdsl[lsp])"),
}

#: commands whose work and memory the input bounds: they run without the cyclic garbage
#: collector (reference counting frees what they drop), and `console` ends their process
#: at once (the collector and the teardown were some 25 ms of a 100 ms `primdsl check`)
BOUNDED = frozenset({"check", "fmt", "compile", "schema", "report", "graph"})


def _plugins() -> dict[str, object]:
    """Commands of other packages (entry point group ``primdsl.commands``), loaded on demand."""
    from importlib.metadata import entry_points

    found: dict[str, object] = {}
    for ep in entry_points(group="primdsl.commands"):
        if ep.name not in COMMANDS:
            found[ep.name] = ep
    return found


def _command_word(argv: Sequence[str]) -> str | None:
    for word in argv:
        if not word.startswith("-"):
            return word
        if word == "--":
            return None
    return None


def build_parser(argv: Sequence[str] | None = None) -> Parser:
    """The parser of `primdsl`. With `argv`, only the command it names is configured (and
    imported); without, every command is."""
    from importlib import import_module

    p = Parser(prog="primdsl", description="Compile and run tasks written in primitive finger actions.")
    p.add_argument("--version", action="version", version=f"primdsl {_version()}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    chosen = _command_word(argv) if argv is not None else None
    plugins = _plugins() if chosen is None or chosen not in COMMANDS else {}
    for name, (module, help_) in COMMANDS.items():
        parser = sub.add_parser(name, help=help_)
        if argv is None or name == chosen:
            import_module(module).configure(parser)
    for name, ep in plugins.items():
        try:
            command = ep.load()
        except Exception as exc:  # a broken plugin must not break primdsl
            print(f"primdsl: command {name!r} of {ep.value} cannot be loaded: {exc}", file=sys.stderr)
            continue
        command.configure(sub.add_parser(name, help=getattr(command, "HELP", "")))
    return p


def _version() -> str:
    from primdsl import __version__

    return __version__


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; its exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if _command_word(argv) not in BOUNDED or not gc.isenabled():
        return _main(argv)
    gc.disable()
    try:
        return _main(argv)
    finally:
        gc.enable()


def console() -> None:
    """The `primdsl` program: `main`; a command of `BOUNDED` flushes its output and ends
    the process at once (it holds nothing that an exit handler or a finalizer must close)."""
    status = main()
    if _command_word(sys.argv[1:]) in BOUNDED:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
        except (BrokenPipeError, ValueError):  # a reader that went away, a closed stream
            pass
        os._exit(status)
    sys.exit(status)


def _main(argv: list[str]) -> int:
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    if not getattr(args, "command", None):
        parser.print_help()
        return EXIT_USAGE
    if not hasattr(args, "func"):  # a command without configure's func
        parser.parse_args([args.command, "--help"])
        return EXIT_USAGE
    try:
        return args.func(args)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return EXIT_OK
    except Exception as exc:  # never a traceback for a user
        if os.environ.get("PRIMDSL_DEBUG"):
            raise
        print(f"primdsl: internal error: {type(exc).__name__}: {exc} (set PRIMDSL_DEBUG=1 for the traceback; "
              "please report it)", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    console()
