"""`primdsl sweep FILE --hand H --param NAME=LOW..HIGH:N ... --trials T`: the success of a
task over a grid of parameter values (several --param give their product), each point
over the same seeds. Text: a table a point; JSON: `primdsl.sim.sweep.SweepResult.to_dict`.
`--out DIR` journals each trial, writes sweep.json and the plot; `--resume` continues."""
from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from .common import EXIT_ERRORS, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE
from .run import add_engine_options, add_task_options, engine_check, get_faults

HELP = "success over a grid of parameter values (each point over the same seeds)"


def configure(s: argparse.ArgumentParser) -> None:
    s.set_defaults(func=run)
    s.add_argument("file", metavar="FILE", help="a task file")
    add_task_options(s)
    s.add_argument("--param", action="append", default=[], required=True, metavar="NAME=LOW..HIGH:N",
                   help="N values of a parameter from LOW to HIGH, with units (e.g. 'f_grasp=2 N..10 N:5'); "
                   "repeat for the product of several")
    s.add_argument("--trials", type=int, default=10, metavar="T", help="seeds per point (default 10)")
    s.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the first trial (default 0)")
    s.add_argument("--wall-limit", type=float, default=None, metavar="SEC", help="wall seconds a trial may take")
    s.add_argument("--format", choices=("text", "json"), default="text")
    add_engine_options(s)
    s.add_argument("--out", metavar="DIR", help="journal every trial here; at the end sweep.json and the plot")
    s.add_argument("--resume", action="store_true", help="continue the sweep in --out DIR")


def prepare(args: argparse.Namespace, command: str, *, grid: bool) -> tuple[Any, int | None]:
    """(ranges, base plan, faults, jobs) or (None, exit status) after a one-line error;
    nothing runs before every input is checked."""
    from primdsl.sim.run import plan
    from primdsl.sim.sweep import SweepInputError, check_ranges, parse_range

    from .run import _report_problem

    def fail(message: str) -> tuple[None, int]:
        print(f"primdsl {command}: {message}", file=sys.stderr)
        return None, EXIT_USAGE

    try:
        ranges = [parse_range(t, grid=grid) for t in args.param]
    except SweepInputError as exc:
        return fail(str(exc))
    if args.trials < 1:
        return fail("--trials must be at least 1")
    faults, status = get_faults(args, command)
    if status is not None:
        return None, status
    base = plan(args.file, args.hand, args.scene, overrides=args.set, rig=args.rig, tip_sensors=args.tip_sensors)
    if base.problem is not None:
        return None, _report_problem(base, getattr(args, "format", "text"))
    try:
        check_ranges(args.file, ranges, args.set)
    except SweepInputError as exc:
        return fail(str(exc))
    jobs, status = engine_check(args, command)
    if status is not None:
        return None, status
    return (ranges, base, faults, jobs), None


def run(args: argparse.Namespace) -> int:
    from primdsl.sim.engines import EngineError
    from primdsl.sim.run import WALL_LIMIT
    from primdsl.sim.sweep import (Interrupted, OutError, SweepInputError, grid, plan_points, run_points,
                                   write_sweep_out)

    from .term import Bar

    if args.resume and not args.out:
        print("primdsl sweep: --resume needs --out DIR", file=sys.stderr)
        return EXIT_USAGE
    got, status = prepare(args, "sweep", grid=True)
    if got is None:
        return status
    ranges, base, faults, jobs = got
    points = grid(ranges)
    try:
        plans = plan_points(args.file, args.hand, ranges, points, args.scene, args.set, rig=args.rig,
                            tip_sensors=args.tip_sensors)
    except SweepInputError as exc:
        print(f"primdsl sweep: {exc}", file=sys.stderr)
        return EXIT_USAGE
    bar = Bar(len(points) * args.trials, "points' trials", enabled=not args.no_progress)
    interrupted = False
    try:
        with bar:
            result = run_points(plans, ranges, points, seed=args.seed, trials=args.trials, faults=faults,
                                engine=args.engine, jobs=jobs, address=args.address, out=args.out,
                                resume=args.resume, on_trial=lambda v, r: bar.advance(r.success),
                                wall_limit=args.wall_limit or WALL_LIMIT)
    except Interrupted as exc:
        result, interrupted = exc.summary, True
    except OutError as exc:
        print(f"primdsl sweep: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except EngineError as exc:
        print(f"primdsl sweep: {exc}", file=sys.stderr)
        return EXIT_ERRORS
    text = sweep_text(result)
    if args.out:
        write_sweep_out(args.out, result, text)
    if args.format == "json":
        print(json.dumps(result.to_dict(), indent=2))
    else:
        print(text)
        if args.out:
            print(f"results: {args.out}/trials.jsonl, sweep.json, summary.txt, success.png")
    if interrupted:
        again = f"; continue with --resume --out {args.out}" if args.out else ""
        done = sum(p.trials for p in result.points)
        print(f"interrupted: {done} of {len(points) * args.trials} trials finished{again}", file=sys.stderr)
        return EXIT_INTERRUPTED
    return EXIT_OK


def sweep_text(res: Any) -> str:
    from primdsl.sim.run import wilson

    from .term import table

    names = [f"{r.name} ({r.unit})" if r.unit else r.name for r in res.ranges]
    extra = "".join([f", faults {res.faults}" if res.faults else "", f", {res.jobs} jobs" if res.jobs > 1 else "",
                     f", engine {res.engine}" if res.engine != "local" else "",
                     "".join(f", --set '{x}'" for x in res.overrides)])
    lines = [f"{res.task} on {res.hand} in {res.scene}: {len(res.points)} points x seeds {res.seed}-"
             f"{res.seed + res.trials - 1}{extra}"]
    if res.interrupted:
        lines.append("  interrupted: the points below hold the trials that finished")
    if res.resumed:
        lines.append(f"  resumed: {res.resumed} trials read back from the journal")
    rows = []
    for p in res.points:
        n, k = p.trials, p.successes
        lo, hi = wilson(k, n)
        fails = p.to_dict()["failures"]
        rows.append([*(f"{v:g}" for v in p.values.values()), f"{k}/{n}",
                     f"{100 * k / n:.0f} %" if n else "-", f"{100 * lo:.0f}-{100 * hi:.0f} %" if n else "-",
                     ", ".join(f"{c} {m}" for c, m in list(fails.items())[:3])])
    lines.append(table([*names, "successes", "rate", "95 % interval", "failures"], rows,
                       right=tuple(range(len(names) + 3))))
    ran = sum(p.trials for p in res.points) - res.resumed
    if res.elapsed > 0 and ran:
        lines.append(f"  throughput: {ran} trials in {res.elapsed:.1f} s = {ran / res.elapsed:.2f} trials/s")
    return "\n".join(lines)
