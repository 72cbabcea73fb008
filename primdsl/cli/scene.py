"""`primdsl scene list|new|check`: the scenes `primdsl run` knows, a new scene file, a check.

* ``list``: every scene of the registry (`primdsl.sim.scenes.SCENES`) with where it comes
  from (primdsl's Python scenes, the shipped scene files, other packages' entry points);
* ``new NAME -o FILE``: a commented scene file (`TEMPLATE`: a box on a table, two fingers
  f1 and f2, faces 1-3) that runs as it is with ``tasks/pinch_lift.prim``;
* ``check FILE``: every error of a scene file, ``file:line:col`` with the line and a caret;
  with ``--build`` the scene is also built in MuJoCo (a bad mesh or MJCF shows there).
Importing this module is cheap (argparse only).
"""
from __future__ import annotations

import argparse
import sys

from .common import EXIT_ERRORS, EXIT_OK, EXIT_USAGE, emit

HELP = "the scenes of `primdsl run`: list them, write a new scene file, check one"

TEMPLATE = '''# {name}: a scene for `primdsl run` (docs/scenes.md is the reference of every key).
# Values carry their units ("40 mm", "50 g", "30 deg"); "a..b" is a range drawn per trial
# from the trial's seed. Positions are in the world; the task frame's origin sits at
# [frame] origin (default: the world's origin), with the world's axes.
name = "{name}"
description = "a box on a table, for a two-finger pinch from -y and +y"
# timestep = "1 ms"        # physics step
# settle = "0.2 s"         # the hand holds its last setpoints this long before the verdict
# sensor_noise = "0.01 N"  # std of every fingertip force reading

[palm]
start = "0, 0, 90 mm"      # where the palm waits, task frame

# one [[finger]] per task finger, by the task's finger names: its fingertip (a sphere)
# at the start, task frame
[[finger]]
name = "f1"
start = "0, -42, 15 mm"
radius = "6 mm"

[[finger]]
name = "f2"
start = "0, 42, 15 mm"
radius = "6 mm"

[[body]]
name = "table"
shape = "box"              # box, cylinder, capsule, sphere, mesh
size = "400, 400, 40 mm"   # full extents
pos = "0, 0, -20 mm"       # centre
color = "wood"

[[body]]
name = "box"
shape = "box"
size = "30..40, 30..40, 30 mm"
pos = "-2..2, -2..2, 15 mm"
free = true                # a free body (default: fixed to the world)
mass = "50..80 g"
friction = "0.7..1.0"
color = "orange"

# the task faces the scene offers: the task's face ids, the body and side they lie on
[[face]]
id = 1
body = "box"
side = "-y"

[[face]]
id = 2
body = "box"
side = "+y"

[[face]]
id = 3
body = "box"
side = "+z"

[verdict]
success = "rise(box) > 20 mm for 0.3 s and contact(box, f1) and contact(box, f2)"
otherwise = "not_lifted"   # the class when success does not hold and no failure does

[[failure]]
class = "dropped"
when = "ever(rise(box) > 10 mm) and rise(box) < 5 mm"
'''


def configure(p: argparse.ArgumentParser) -> None:
    p.set_defaults(func=lambda a: _usage(p))
    sub = p.add_subparsers(dest="scene_command", metavar="SUBCOMMAND")
    ls = sub.add_parser("list", help="every scene with where it comes from")
    ls.add_argument("--format", choices=("text", "json"), default="text")
    ls.set_defaults(func=list_scenes)
    new = sub.add_parser("new", help="write a commented scene file that runs as it is")
    new.add_argument("name", metavar="NAME", help="the scene's name (letters, digits, _)")
    new.add_argument("-o", "--output", metavar="FILE", help="where to write it (default: stdout)")
    new.add_argument("--force", action="store_true", help="overwrite FILE if it exists")
    new.set_defaults(func=new_scene)
    chk = sub.add_parser("check", help="check scene files: every error with file:line:col")
    chk.add_argument("files", nargs="+", metavar="FILE")
    chk.add_argument("--build", action="store_true", help="also build each scene in MuJoCo")
    chk.set_defaults(func=check_scenes)


def _usage(p: argparse.ArgumentParser) -> int:
    p.print_help(sys.stderr)
    return EXIT_USAGE


def list_scenes(args: argparse.Namespace) -> int:
    import json

    from primdsl.sim.scenes import entries

    rows = []
    for name, e in entries():
        if isinstance(e, str):  # a broken plugin is listed, not fatal
            rows.append({"name": name, "origin": "entry point", "description": e})
            continue
        faces = ", ".join(f"{k}" for k in (e.offer.faces or {})) or "-"
        rows.append({"name": e.name, "origin": e.origin, "description": e.description, "faces": faces,
                     "aliases": list(e.aliases)})
    if args.format == "json":
        print(json.dumps(rows, indent=2))
        return EXIT_OK
    w = max(len(r["name"]) for r in rows)
    for r in rows:
        print(f"{r['name']:<{w}}  {r['origin']}")
        print(f"{'':<{w}}  {r['description']}" + (f" (faces {r['faces']})" if r.get("faces", "-") != "-" else ""))
    return EXIT_OK


def new_scene(args: argparse.Namespace) -> int:
    import re
    from pathlib import Path

    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", args.name):
        print(f"primdsl scene new: {args.name!r} is not a name (letters, digits and _, starting with a letter)",
              file=sys.stderr)
        return EXIT_USAGE
    if args.output and Path(args.output).exists() and not args.force:
        print(f"primdsl scene new: {args.output} exists (give --force to overwrite it)", file=sys.stderr)
        return EXIT_USAGE
    status = emit(TEMPLATE.format(name=args.name), args.output)
    if status == EXIT_OK and args.output:
        print(f"wrote {args.output}: primdsl scene check {args.output}; run a task in it with "
              f"--scene {args.output} (tasks/pinch_lift.prim fits it)", file=sys.stderr)
    return status


def check_scenes(args: argparse.Namespace) -> int:
    from primdsl.sim.scenes import SceneFileError, load_spec

    errors = 0
    for f in args.files:
        try:
            spec = load_spec(f)
        except SceneFileError as exc:
            print(exc.render(), file=sys.stderr)
            errors += len(exc.diagnostics)
            continue
        if args.build:
            problem = _build(spec)
            if problem:
                print(problem, file=sys.stderr)
                errors += 1
                continue
        print(f"ok: {f}: scene {spec.name!r}, {len(spec.bodies)} bodies, {len(spec.faces)} faces, "
              f"{len(spec.fingers)} fingers")
    if errors:
        print(f"{errors} error{'s' if errors != 1 else ''}", file=sys.stderr)
    return EXIT_ERRORS if errors else EXIT_OK


def _build(spec) -> str | None:
    """Build the scene (seed 0) with a rig of its fingers in MuJoCo; the error, or None."""
    from primdsl.diagnostics import error, render
    from primdsl.source import Span

    try:
        import mujoco

        from primdsl.sim.rig import add_rig
        from primdsl.sim.scene import SimFinger, SimHand
        from primdsl.sim.scenes.data import DataScene

        scene = DataScene(spec, 0)
        palm = scene.palm_home()
        fingers = tuple(SimFinger(f.name, f.name, ("x", "y", "z"), tuple(q.lo - p for q, p in zip(f.start, palm)),
                                  tip_size=(f.radius.lo,)) for f in spec.fingers)
        ms = mujoco.MjSpec()
        ms.compiler.degree = False
        add_rig(ms, SimHand("check", fingers), scene.nominal_frame(), palm)
        scene.build(ms)
        model = ms.compile()
        scene.bind(model, mujoco.MjData(model))
    except Exception as exc:
        d = error("C011", f"MuJoCo cannot build scene {spec.name!r}: {exc}", Span(spec.path, 1, 1, 1, 2))
        return render(d, {spec.path: spec.source} if spec.source is not None else {})
    return None
