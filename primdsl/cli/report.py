"""`primdsl report FILE [--hand H]... [--all-hands] [--format text|md|html|json]`: Table I,
the hand the task needs and which hands can do it. Imports no mujoco, numpy or matplotlib,
except for `--hand MODEL.xml`, which imports the MJCF model."""
from __future__ import annotations

import sys

from .common import EXIT_ERRORS, add_set, emit, load_task

FORMATS = ("text", "md", "html", "json")


def configure(r) -> None:
    r.add_argument("file", nargs="?", metavar="FILE")
    r.add_argument("--state", action="append", default=[], metavar="'NAME: EXPR'",
                   help="an action state to analyse instead of a file (repeatable), as in 'check'")
    r.add_argument("--hand", action="append", default=[], metavar="PROFILE.toml|MODEL.xml|NAME",
                   help="a hand profile or MuJoCo model to check the task against (repeatable)")
    r.add_argument("--all-hands", action="store_true", help="check against every shipped hand profile "
                   "(the default for --format html when no --hand is given)")
    r.add_argument("--tip-sensors", action="store_true", help="an MJCF model (.xml) as the articulated simulation "
                   "offers it: on an arm, with fingertip force sensors added where it has none (as primdsl run)")
    r.add_argument("--format", choices=FORMATS, default="text")
    r.add_argument("-o", "--output", metavar="PATH", help="write the report here instead of to stdout")
    add_set(r)
    r.set_defaults(func=run)


def load_hands(paths: list[str], all_hands: bool, tip_sensors: bool = False) -> tuple[list, list[str]]:
    """(profiles, problems): `--hand` files (TOML profiles or MJCF models), shipped profile
    names (`fig6_minimal`) and `--all-hands`; with `tip_sensors` an MJCF model is the
    profile the articulated simulation offers (`primdsl.sim.articulated.simulated`)."""
    from primdsl.analysis.matching import resolve_hand
    from primdsl.hands import ProfileError, load_profiles

    profiles: list = []
    problems: list[str] = []
    if all_hands:
        try:
            profiles += list(load_profiles().values())
        except ProfileError as error:
            problems += error.messages
    for path in paths:
        try:
            profile = resolve_hand(path)  # a TOML profile, an MJCF model or a shipped name
            if tip_sensors and str(path).lower().endswith((".xml", ".mjcf")):
                from primdsl.sim.articulated.simulated import simulated_profile

                profile = simulated_profile(profile, tip_sensors=True)
            profiles.append(profile)
        except ProfileError as error:
            problems += error.messages
    return profiles, problems


def run(args) -> int:
    from primdsl.analysis.reports import report

    doc, status = load_task(args)
    if doc is None:
        return status
    profiles, problems = load_hands(args.hand, args.all_hands or (args.format == "html" and not args.hand),
                                    getattr(args, "tip_sensors", False))
    if problems:
        for message in problems:
            print(message, file=sys.stderr)
        return EXIT_ERRORS
    text = report(doc, profiles).render(args.format)
    added = [f"{p.name}: a fingertip force sensor on {f.name}" for p in profiles for f in p.fingers
             if "added in simulation" in f.source]
    if added and args.format in ("text", "md"):  # what --tip-sensors gave the hands
        text = text.rstrip("\n") + "\n\nadded in simulation (--tip-sensors): " + "; ".join(added) + "\n"
    return emit(text, args.output)
