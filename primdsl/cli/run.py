"""`primdsl run FILE --hand H`: run a task's compiled program on a hand in a MuJoCo scene.

Trial i uses seed S+i whatever the engine and the number of jobs (same results). Text
output is a line per trial as it finishes, then the summary and a table of outcomes; JSON
(`primdsl.sim.run.Summary.to_dict`) only at the end. `--out DIR` journals each trial,
`--resume` continues. The options: `primdsl run --help`, docs/reliability.md and
docs/scale.md. Importing this module is cheap (argparse only).
"""
from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from .common import EXIT_ERRORS as EXIT_FAIL, EXIT_OK, EXIT_USAGE, missing_extra


def configure(r: argparse.ArgumentParser) -> None:
    r.set_defaults(func=run)
    r.add_argument("file", metavar="FILE", help="a task file")
    add_task_options(r)
    r.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the first trial (default 0)")
    r.add_argument("--trials", type=int, default=1, metavar="N", help="number of trials (default 1)")
    r.add_argument("--format", choices=("text", "json"), default="text")
    r.add_argument("--plot", metavar="FIG.png", help="draw the scene's figure of the trials")
    r.add_argument("--trace", metavar="TRACE.jsonl", help="write every tick as a JSON line")
    r.add_argument("--view", action="store_true", help="open MuJoCo's viewer (real time) where a display exists")
    r.add_argument("--wall-limit", type=float, default=None, metavar="SEC",
                   help="wall seconds a trial may take (default 60)")
    r.add_argument("-q", "--quiet", action="store_true", help="text: the summary only, no line per trial")
    add_engine_options(r)
    r.add_argument("--out", metavar="DIR", help="append each finished trial to DIR/trials.jsonl; at the end the "
                   "summary and plots")
    r.add_argument("--resume", action="store_true", help="continue the run in --out DIR: only the seeds it lacks")
    r.add_argument("--stills", nargs="?", const="", metavar="DIR",
                   help="a PNG of the first trial at every action state and at the verdict, in DIR "
                   "(default: OUT/stills with --out, else stills)")
    r.add_argument("--video", metavar="FILE.mp4", help="an H.264 video of the first trial (needs primdsl[video])")
    r.add_argument("--fps", type=float, default=30.0, metavar="N", help="video frames per second of sim time (default 30)")
    r.add_argument("--size", default="640x480", metavar="WxH", help="picture size in pixels (default 640x480)")
    r.add_argument("--camera", default="default", metavar="NAME",
                   help="the camera of stills and video: 'default' (every scene) or one the scene declares")


def add_task_options(r: argparse.ArgumentParser) -> None:
    """--hand, --scene, --set, --faults, --fault-file (run, sweep, tune)."""
    from .common import add_set

    r.add_argument("--hand", required=True, metavar="PROFILE", help="a hand profile (.toml), an MJCF model (.xml) "
                   "or the name of a shipped profile (utah_mit)")
    r.add_argument("--rig", action="store_true",
                   help="simulate an MJCF hand (.xml) on the idealised rig instead of its own articulated bodies")
    r.add_argument("--tip-sensors", action="store_true",
                   help="give every fingertip without force sensing a 3-axis contact force sensor in simulation")
    r.add_argument("--scene", metavar="NAME|FILE", help="the scene: a registered name or a scene file (.toml) "
                   "(default: the one the task file names; `primdsl scene list`)")
    add_set(r)
    r.add_argument("--faults", metavar="PROFILE",
                   help="inject a fault profile (default: none; 'default' is the documented one)")
    r.add_argument("--fault-file", metavar="FILE", help="the fault profiles (default: the shipped faults.toml)")


def add_engine_options(r: argparse.ArgumentParser) -> None:
    """--engine, --address, --jobs, --no-progress (run, sweep, tune)."""
    r.add_argument("--engine", choices=("local", "ray"), default="local",
                   help="where trials run: worker processes here (default) or Ray (extra [ray]); same results")
    r.add_argument("--address", metavar="HOST:PORT", help="--engine ray: join this Ray cluster (default: a local Ray)")
    r.add_argument("-j", "--jobs", type=int, default=1, metavar="K",
                   help="run the trials in K workers (0: one per CPU; default 1); same results")
    r.add_argument("--no-progress", action="store_true", help="no progress bar, even on a terminal")


def engine_check(args: argparse.Namespace, command: str) -> tuple[int, int | None]:
    """(jobs, None) or (0, exit status) after a one-line error: --jobs, --address, and
    for Ray its extra and the cluster's address, before any trial starts."""
    import os

    if args.jobs < 0:
        print(f"primdsl {command}: --jobs must be 0 (one per CPU) or more", file=sys.stderr)
        return 0, EXIT_USAGE
    jobs = args.jobs if args.jobs > 0 else (os.cpu_count() or 1)
    if args.address and args.engine != "ray":
        print(f"primdsl {command}: --address is for --engine ray", file=sys.stderr)
        return 0, EXIT_USAGE
    if args.engine == "ray":
        try:
            import ray  # noqa: F401
        except ImportError:
            from .common import missing_extra

            return 0, missing_extra("--engine ray", "ray", "ray")
        if args.address:
            from primdsl.sim.engines import EngineError
            from primdsl.sim.engines.ray import check_address

            try:
                check_address(args.address)
            except EngineError as exc:
                print(f"primdsl {command}: {exc}", file=sys.stderr)
                return 0, EXIT_USAGE
    elif jobs > 1:
        from primdsl.sim.engines.local import prestart

        prestart()  # the fork server imports mujoco while the plan is built here
    return jobs, None


def get_faults(args: argparse.Namespace, command: str) -> tuple[Any, int | None]:
    from primdsl.sim.faults import FaultError, get_profile

    try:
        return get_profile(args.faults, args.fault_file), None
    except FaultError as exc:
        print(f"primdsl {command}: {exc}", file=sys.stderr)
        return None, EXIT_USAGE


def run(args: argparse.Namespace) -> int:
    from primdsl import api
    from primdsl.sim.engines import EngineError, MissingExtra
    from primdsl.sim.run import WALL_LIMIT, plan
    from primdsl.sim.sweep import Interrupted, OutError, run_trials, write_out

    from .common import EXIT_INTERRUPTED
    from .term import Bar

    if args.trials < 1:
        print("primdsl run: --trials must be at least 1", file=sys.stderr)
        return EXIT_USAGE
    if args.plot:
        from primdsl.sim.plot import have_matplotlib

        if not have_matplotlib():
            return missing_extra("--plot", "plot", "matplotlib")
    if args.resume and not args.out:
        print("primdsl run: --resume needs --out DIR", file=sys.stderr)
        return EXIT_USAGE
    if args.engine != "local" and (args.view or args.trace):
        print("primdsl run: --view and --trace need --engine local", file=sys.stderr)
        return EXIT_USAGE
    if args.view:
        args.jobs = 1
    faults, status = get_faults(args, "run")
    if status is not None:
        return status
    capture, status = _capture(args)
    if status != EXIT_OK:
        return status
    if capture is not None:
        if args.engine != "local":
            print("primdsl run: --stills and --video need --engine local", file=sys.stderr)
            return EXIT_USAGE
        args.jobs = 1  # the first trial is recorded in this process
    jobs, status = engine_check(args, "run")
    if status is not None:
        return status
    p = plan(args.file, args.hand, args.scene, overrides=args.set, rig=args.rig, tip_sensors=args.tip_sensors)
    if p.problem is not None:
        return _report_problem(p, args.format)
    if p.diagnostics:
        print(api.render(p.diagnostics, p.doc.sources if p.doc else None), file=sys.stderr)
    text = args.format == "text"
    n = args.trials
    bar = Bar(n, enabled=not args.no_progress and not args.view)

    def each(i: int, r: Any) -> None:
        if text and not args.quiet:
            bar.say(trial_line(i, n, r))
        bar.advance(r.success)

    if capture is not None:
        from primdsl.sim.pictures import RenderError, check_gl

        try:
            check_gl()
        except RenderError as exc:
            print(f"primdsl run: {exc}", file=sys.stderr)
            return EXIT_USAGE
    trace = open(args.trace, "w", encoding="utf-8") if args.trace else None
    interrupted = False
    try:
        with bar:
            summary = run_trials(p, args.seed, n, on_trial=each,
                                 record="first" if (args.plot or args.out) else "none",
                                 wall_limit=args.wall_limit or WALL_LIMIT, view=args.view, trace=trace,
                                 jobs=jobs, faults=faults, engine=args.engine, address=args.address,
                                 out=args.out, resume=args.resume, capture=capture)
    except Interrupted as exc:
        summary, interrupted = exc.summary, True
    except (OutError, MissingExtra) as exc:  # MissingExtra before the EngineError it is
        print(f"primdsl run: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except EngineError as exc:
        print(f"primdsl run: {exc}", file=sys.stderr)
        return EXIT_FAIL
    except Exception as exc:
        if type(exc).__name__ != "RenderError":
            raise
        print(f"primdsl run: {exc}", file=sys.stderr)
        return EXIT_USAGE
    finally:
        if trace is not None:
            trace.close()
    if args.plot and summary.results:
        from primdsl.sim.plot import save_plot

        save_plot(args.plot, summary)
    report = summary_text(summary) + ("\n" + summary_table(summary) if summary.results else "")
    if args.out:
        write_out(args.out, summary, report)
        from primdsl.sim.report_page import write_report

        write_report(args.out, summary, stills=capture.stills_dir if capture is not None else None)
    if text:
        print(report)
        if args.plot:
            print(f"plot: {args.plot}")
        if args.trace:
            print(f"trace: {args.trace}")
        if args.out:
            print(f"results: {args.out}/trials.jsonl, summary.json, summary.txt, report.html, plots")
        if summary.frames.get("stills") is not None:
            st = summary.frames["stills"]
            print(f"stills: {len(st)} PNGs in {capture.stills_dir}" if st else "stills: none")
        if summary.frames.get("video"):
            v = summary.frames["video"]
            print(f"video: {v['path']} ({v['frames']} frames at {v['fps']:g} fps)")
    else:
        print(json.dumps(summary.to_dict(), indent=2))
    if interrupted:
        again = f"; continue with --resume --out {args.out}" if args.out else ""
        print(f"interrupted: {summary.trials} of {n} trials finished{again}", file=sys.stderr)
        return EXIT_INTERRUPTED
    return EXIT_OK if summary.successes == summary.trials else EXIT_FAIL


def _capture(args: argparse.Namespace) -> tuple[Any, int]:
    """The `Capture` of --stills/--video (or None), and an exit status: a bad --size, a
    missing [video] extra, no offscreen OpenGL are usage errors (before any trial)."""
    if args.stills is None and not args.video:
        return None, EXIT_OK
    from pathlib import Path

    from primdsl.sim.pictures import Capture, RenderError, prepare_gl, video_available

    try:
        w, h = (int(v) for v in args.size.lower().split("x"))
        if w < 16 or h < 16 or w > 4096 or h > 4096:
            raise ValueError
    except ValueError:
        print(f"primdsl run: --size must be WxH in pixels (16 to 4096), e.g. 640x480; got {args.size!r}", file=sys.stderr)
        return None, EXIT_USAGE
    if args.fps <= 0:
        print("primdsl run: --fps must be above 0", file=sys.stderr)
        return None, EXIT_USAGE
    if args.video and not video_available():
        from .common import missing_extra

        return None, missing_extra("--video", "video", "imageio and imageio-ffmpeg")
    try:
        prepare_gl()
    except RenderError as exc:
        print(f"primdsl run: {exc}", file=sys.stderr)
        return None, EXIT_USAGE
    stills = None
    if args.stills is not None:
        stills = Path(args.stills) if args.stills else (Path(args.out) / "stills" if args.out else Path("stills"))
    return Capture(stills, args.video, fps=args.fps, size=(w, h), camera=args.camera), EXIT_OK


def _report_problem(p: Any, fmt: str) -> int:
    from primdsl import api

    if p.problem == "infeasible":
        m = p.mapping
        if fmt == "json":
            print(json.dumps({"task": p.task, "hand": p.hand, "feasible": False, "trials": 0,
                              "unmet": m.unmet, "suggestions": m.suggestions}, indent=2))
        else:
            lines = [f"{p.message}: no simulation was run.", "unmet requirements:"]
            lines += [f"  - {u}" for u in m.unmet]
            if m.suggestions:
                lines += ["suggestions:"] + [f"  - {s}" for s in m.suggestions]
            print("\n".join(lines))
        return EXIT_FAIL
    if p.diagnostics:
        print(api.render(p.diagnostics, p.doc.sources if p.doc else None), file=sys.stderr)
    print(f"primdsl run: {p.message}", file=sys.stderr)
    return EXIT_USAGE if p.problem == "scene" else EXIT_FAIL


def trial_line(i: int, n: int, r: Any) -> str:
    w = len(str(n))
    head = f"trial {i + 1:>{w}}/{n}  seed {r.seed:<4} "
    times = f"sim {r.sim_s:6.2f} s  wall {r.wall_s:5.2f} s"
    if r.success:
        return f"{head} ok      {times}  {r.detail}"
    where = f" at {r.state}" + (f" ({r.where})" if r.where else "") if r.state else ""
    return f"{head} FAILED  {times}  {r.failure}{where}: {r.detail}"


def summary_text(s: Any) -> str:
    from primdsl.sim.run import wilson

    n, k = s.trials, s.successes
    lo, hi = wilson(k, n)
    planned = s.planned or n
    seeds = f"seed {s.seed}" if planned == 1 else f"seeds {s.seed}-{s.seed + planned - 1}"
    extra = "".join([f", faults {s.faults}" if s.faults else "",
                     f", {s.jobs} jobs" if s.jobs > 1 else "",
                     f", engine {s.engine}" if s.engine != "local" else "",
                     "".join(f", --set '{x}'" for x in s.overrides)])
    lines = [f"{s.task} on {s.hand} in {s.scene}, {seeds}{extra}:"]
    if s.interrupted:
        lines.append(f"  interrupted: {n} of {planned} trials finished")
    if s.resumed:
        lines.append(f"  resumed: {s.resumed} trials read back from the journal, {s.ran} run now")
    if not n:
        return "\n".join(lines + ["  no trial finished"])
    lines += [
        f"  successes {k}/{n} = {100 * k / n:.1f} % (95 % Wilson interval {100 * lo:.1f}-{100 * hi:.1f} %)",
        f"  per trial: sim {s.mean('sim_s'):.2f} s, wall {s.mean('wall_s'):.3f} s; the episode "
        f"{s.mean('run_s'):.3f} s, of it mj_step {s.mean('physics_s'):.3f} s (ratio {s.overhead_ratio:.2f})",
    ]
    if s.failures:
        parts = []
        for cls, c in s.failures.items():
            seeds_of = [str(r.seed) for r in s.results if r.failure == cls][:5]
            more = ", ..." if c > 5 else ""
            parts.append(f"{cls} {c} (seed {', '.join(seeds_of)}{more})")
        lines.append("  failures: " + "; ".join(parts))
    else:
        lines.append("  failures: none")
    if s.elapsed > 0 and s.ran:
        lines.append(f"  throughput: {s.ran} trials in {s.elapsed:.1f} s = {s.ran / s.elapsed:.2f} trials/s "
                     f"({s.jobs} job{'s' if s.jobs != 1 else ''}, engine {s.engine}, {s.simulator})")
    injected = [r.faults for r in s.results if r.faults]
    if injected:
        drops = sum(f.get("dropped", 0) for f in injected)
        slips = sum(f.get("slips", 0) for f in injected)
        lines.append(f"  faults {s.faults}: {drops} dropped sensor samples, {slips} fingertip slip events "
                     f"over {len(injected)} trials")
    return "\n".join(lines)


def summary_table(s: Any) -> str:
    """One row per outcome: count, share, the first seeds, and for failures the program
    state (and source line) they most often ended in."""
    from collections import Counter

    from .term import table

    n = s.trials
    rows = []
    ok = [r.seed for r in s.results if r.success]
    if ok:
        rows.append(("success", str(len(ok)), f"{100 * len(ok) / n:.1f} %", _seeds(ok), ""))
    for cls, c in s.failures.items():
        rs = [r for r in s.results if r.failure == cls]
        where = Counter((r.state, r.where) for r in rs if r.state).most_common(1)
        at = f"{where[0][0][0]}" + (f" ({where[0][0][1]})" if where[0][0][1] else "") if where else ""
        rows.append((cls or "?", str(c), f"{100 * c / n:.1f} %", _seeds([r.seed for r in rs]), at))
    return table(("outcome", "trials", "share", "seeds", "where (most often)"), rows, right=(1, 2))


def _seeds(seeds: list[int], k: int = 5) -> str:
    return ", ".join(str(x) for x in seeds[:k]) + (", ..." if len(seeds) > k else "")
