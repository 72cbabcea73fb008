"""`primdsl run FILE --hand H`: run a task's compiled program on a hand in a MuJoCo scene.

Trial i uses seed S+i whatever the number of jobs (`--jobs K` runs them in K worker
processes with the same results). Text output is a line per trial as it finishes, then the
summary and a table of outcomes; JSON (`primdsl.sim.run.Summary.to_dict`) only at the end.
The options are described in `primdsl run --help` and docs/reliability.md. Importing this
module is cheap (argparse only).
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
    r.add_argument("--hand", required=True, metavar="PROFILE", help="a hand profile (.toml), an MJCF model (.xml) "
                   "or the name of a shipped profile (utah_mit)")
    r.add_argument("--rig", action="store_true",
                   help="simulate an MJCF hand (.xml) on the idealised rig instead of its own articulated bodies")
    r.add_argument("--tip-sensors", action="store_true",
                   help="give every fingertip without force sensing a 3-axis contact force sensor in simulation")
    r.add_argument("--scene", metavar="NAME|FILE", help="the scene: a registered name or a scene file (.toml) "
                   "(default: the one the task file names; `primdsl scene list`)")
    r.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the first trial (default 0)")
    r.add_argument("--trials", type=int, default=1, metavar="N", help="number of trials (default 1)")
    r.add_argument("--format", choices=("text", "json"), default="text")
    r.add_argument("--plot", metavar="FIG.png", help="draw the scene's figure of the trials")
    r.add_argument("--trace", metavar="TRACE.jsonl", help="write every tick as a JSON line")
    r.add_argument("--view", action="store_true", help="open MuJoCo's viewer (real time) where a display exists")
    r.add_argument("--wall-limit", type=float, default=None, metavar="SEC",
                   help="wall seconds a trial may take (default 60)")
    r.add_argument("-q", "--quiet", action="store_true", help="text: the summary only, no line per trial")
    r.add_argument("-j", "--jobs", type=int, default=1, metavar="K",
                   help="run the trials in K worker processes (0: one per CPU; default 1); same results")
    r.add_argument("--faults", metavar="PROFILE",
                   help="inject a fault profile (default: none; 'default' is the documented one)")
    r.add_argument("--fault-file", metavar="FILE", help="the fault profiles (default: the shipped faults.toml)")
    r.add_argument("--out", metavar="DIR", help="write per-trial results (JSON lines), the summary and plots here")
    r.add_argument("--no-progress", action="store_true", help="no progress bar, even on a terminal")
    r.add_argument("--stills", nargs="?", const="", metavar="DIR",
                   help="a PNG of the first trial at every action state and at the verdict, in DIR "
                   "(default: OUT/stills with --out, else stills)")
    r.add_argument("--video", metavar="FILE.mp4", help="an H.264 video of the first trial (needs primdsl[video])")
    r.add_argument("--fps", type=float, default=30.0, metavar="N", help="video frames per second of sim time (default 30)")
    r.add_argument("--size", default="640x480", metavar="WxH", help="picture size in pixels (default 640x480)")
    r.add_argument("--camera", default="default", metavar="NAME",
                   help="the camera of stills and video: 'default' (every scene) or one the scene declares")


def run(args: argparse.Namespace) -> int:
    import os

    from primdsl import api
    from primdsl.sim.faults import FaultError, get_profile
    from primdsl.sim.run import WALL_LIMIT, plan, run_trials

    if args.trials < 1:
        print("primdsl run: --trials must be at least 1", file=sys.stderr)
        return EXIT_USAGE
    if args.plot:
        from primdsl.sim.plot import have_matplotlib

        if not have_matplotlib():
            return missing_extra("--plot", "plot", "matplotlib")
    jobs = args.jobs if args.jobs > 0 else (os.cpu_count() or 1)
    if args.view:
        jobs = 1
    try:
        faults = get_profile(args.faults, args.fault_file)
    except FaultError as exc:
        print(f"primdsl run: {exc}", file=sys.stderr)
        return EXIT_USAGE
    capture, status = _capture(args)
    if status != EXIT_OK:
        return status
    if capture is not None:
        jobs = 1  # the first trial is recorded in this process
    if jobs > 1 and args.trials > 1:
        from primdsl.sim.sweep import prestart

        prestart()  # the fork server imports mujoco while the plan is built here
    p = plan(args.file, args.hand, args.scene, rig=args.rig, tip_sensors=args.tip_sensors)
    if p.problem is not None:
        return _report_problem(p, args.format)
    if p.diagnostics:
        print(api.render(p.diagnostics, p.doc.sources if p.doc else None), file=sys.stderr)
    text = args.format == "text"
    n = args.trials
    bar = Progress(n, sys.stderr) if not args.no_progress and not args.view and _isatty(sys.stderr) else None

    def each(i: int, r: Any) -> None:
        if bar is not None:
            bar.clear()
        if text and not args.quiet:
            print(trial_line(i, n, r), flush=True)
        if bar is not None:
            bar.update(r)

    trace = open(args.trace, "w", encoding="utf-8") if args.trace else None
    if bar is not None:
        bar.draw()
    from primdsl.sim.sweep import SweepError

    if capture is not None:
        from primdsl.sim.render import RenderError, check_gl

        try:
            check_gl()
        except RenderError as exc:
            print(f"primdsl run: {exc}", file=sys.stderr)
            return EXIT_USAGE
    try:
        summary = run_trials(p, args.seed, n, on_trial=each,
                             record="first" if (args.plot or args.out) else "none",
                             wall_limit=args.wall_limit or WALL_LIMIT, view=args.view, trace=trace,
                             jobs=jobs, faults=faults, capture=capture)
    except SweepError as exc:
        if bar is not None:
            bar.close()
        print(f"primdsl run: {exc}", file=sys.stderr)
        return EXIT_FAIL
    except Exception as exc:
        if type(exc).__name__ != "RenderError":
            raise
        if bar is not None:
            bar.close()
        print(f"primdsl run: {exc}", file=sys.stderr)
        return EXIT_USAGE
    finally:
        if trace is not None:
            trace.close()
        if bar is not None:
            bar.close()
    if args.plot:
        from primdsl.sim.plot import save_plot

        save_plot(args.plot, summary)
    report = summary_text(summary) + "\n" + summary_table(summary)
    if args.out:
        from primdsl.sim.sweep import write_out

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
    return EXIT_OK if summary.successes == summary.trials else EXIT_FAIL


def _capture(args: argparse.Namespace) -> tuple[Any, int]:
    """The `Capture` of --stills/--video (or None), and an exit status: a bad --size, a
    missing [video] extra, no offscreen OpenGL are usage errors (before any trial)."""
    if args.stills is None and not args.video:
        return None, EXIT_OK
    from pathlib import Path

    from primdsl.sim.render import Capture, RenderError, prepare_gl, video_available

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
    seeds = f"seed {s.seed}" if n == 1 else f"seeds {s.seed}-{s.seed + n - 1}"
    extra = "".join([f", faults {s.faults}" if getattr(s, "faults", None) else "",
                     f", {s.jobs} jobs" if getattr(s, "jobs", 1) > 1 else ""])
    lines = [
        f"{s.task} on {s.hand} in {s.scene}, {seeds}{extra}:",
        f"  successes {k}/{n} = {100 * k / n:.1f} % (95 % Wilson interval {100 * lo:.1f}-{100 * hi:.1f} %)",
        f"  per trial: sim {s.mean('sim_s'):.2f} s, wall {s.mean('wall_s'):.3f} s; the episode "
        f"{s.mean('run_s'):.3f} s, of it mj_step {s.mean('physics_s'):.3f} s (ratio {s.overhead_ratio:.2f})",
    ]
    sim = getattr(s, "simulated_hand", None) or {}
    if sim.get("kind") == "articulated":
        lines.append(f"  simulated hand: the articulated model {sim.get('model')} ({sim.get('joints')} finger joints, "
                     "torque-controlled in task space)")
    elif sim:
        lines.append("  simulated hand: the idealised rig (fingertips on Cartesian slides under a box palm)")
    if sim.get("added_sensors"):
        lines.append("  added in simulation: " + ", ".join(sim["added_sensors"]))
    unseen = [r for r in s.results if getattr(r, "unseen", None)]
    if unseen:
        worst = max((c for r in unseen for c in r.unseen), key=lambda c: c["max_force"])
        lines.append(f"  contacts no sensor saw: in {len(unseen)} of {n} trials (largest {worst['max_force']:.2f} N "
                     f"on {worst['body']})")
    if s.failures:
        parts = []
        for cls, c in s.failures.items():
            seeds_of = [str(r.seed) for r in s.results if r.failure == cls][:5]
            more = ", ..." if c > 5 else ""
            parts.append(f"{cls} {c} (seed {', '.join(seeds_of)}{more})")
        lines.append("  failures: " + "; ".join(parts))
    else:
        lines.append("  failures: none")
    if getattr(s, "elapsed", 0.0) > 0:
        lines.append(f"  throughput: {n} trials in {s.elapsed:.1f} s = {n / s.elapsed:.2f} trials/s "
                     f"({s.jobs} job{'s' if s.jobs != 1 else ''})")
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

    n = s.trials
    rows = [("outcome", "trials", "share", "seeds", "where (most often)")]
    ok = [r.seed for r in s.results if r.success]
    if ok:
        rows.append(("success", str(len(ok)), f"{100 * len(ok) / n:.1f} %", _seeds(ok), ""))
    for cls, c in s.failures.items():
        rs = [r for r in s.results if r.failure == cls]
        where = Counter((r.state, r.where) for r in rs if r.state).most_common(1)
        at = f"{where[0][0][0]}" + (f" ({where[0][0][1]})" if where[0][0][1] else "") if where else ""
        rows.append((cls or "?", str(c), f"{100 * c / n:.1f} %", _seeds([r.seed for r in rs]), at))
    widths = [max(len(r[k]) for r in rows) for k in range(5)]
    out = []
    for row in rows:
        cells = [row[0].ljust(widths[0]), row[1].rjust(widths[1]), row[2].rjust(widths[2]),
                 row[3].ljust(widths[3]), row[4]]
        out.append("  " + "  ".join(cells).rstrip())
    return "\n".join(out)


def _seeds(seeds: list[int], k: int = 5) -> str:
    return ", ".join(str(x) for x in seeds[:k]) + (", ..." if len(seeds) > k else "")


def _isatty(stream: Any) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


class Progress:
    """A one-line progress bar on a terminal stream: done/total, failures, rate, ETA."""

    def __init__(self, total: int, stream: Any, width: int = 30) -> None:
        import time

        self.total, self.stream, self.width = total, stream, width
        self.done = self.failed = 0
        self.t0 = time.monotonic()
        self._clock = time.monotonic

    def update(self, r: Any) -> None:
        self.done += 1
        self.failed += 0 if r.success else 1
        self.draw()

    def draw(self) -> None:
        el = self._clock() - self.t0
        frac = self.done / self.total if self.total else 1.0
        fill = int(round(self.width * frac))
        rate = self.done / el if el > 0 and self.done else 0.0
        eta = f"ETA {(self.total - self.done) / rate:4.0f} s" if rate > 0 else "ETA    ? s"
        self.stream.write(f"\r[{'#' * fill}{'.' * (self.width - fill)}] {self.done}/{self.total}  "
                          f"failed {self.failed}  {rate:.2f} trials/s  {eta}")
        self.stream.flush()

    def clear(self) -> None:
        self.stream.write("\r\033[K")
        self.stream.flush()

    def close(self) -> None:
        self.clear()
