"""The towel-picking benchmark: the compiled task on the paper's hand and on Fig. 6's hand.

    python bench/towel.py [--trials 200] [--seed 0] [--hand fig6_minimal --hand yaskawa_4f]
                          [--overhead-seeds 5] [--format text|json] [--out bench/towel_results.json]
                          [--quick]

Measures, per hand, in one run (targets in brackets):

* success over `--trials` randomised stacks (seeds S..S+N-1) with the 95 % Wilson
  interval and the failure classes with their seeds and source lines [>= 99 %];
* wall seconds per trial (mean and max, model build included) and CPU seconds per
  trial (process time: less sensitive than wall time to other work on the machine)
  [<= 2 s wall]; the machine's load average at start and end is printed beside them;
* the margins of the verdict: the largest displacement of a lower towel [< 5 mm], the
  least rise of the top towel [>= 50 mm]; and the error of the Search's gap against
  the ground truth (for the report only: the program never sees it);
* controller + interpreter overhead over bare mj_step of the same episode [<= 15 %],
  two ways, as `bench/cap.py` does: ``in_run`` = wall of `run_program` / the time
  inside mj_step during it (the backend's timer), and ``replay`` = wall of
  `run_program` / the wall of replaying that episode's recorded ctrl (and actuator gain
  switches) with nothing but mj_step; the replay is checked to end where the run ended.
  Beside it a breakdown per tick from an instrumented run: mj_step, the backend's own
  work (`step` minus mj_step, `command`, `force`, `position`) and the interpreter (the
  rest of `run_program`; the timers themselves cost about 0.2 us a call).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from primdsl.sim.run import Plan, TrialResult, plan, wilson  # noqa: E402
from primdsl.sim.sweep import run_trials  # noqa: E402

sys.path.insert(0, str(ROOT / "bench"))
import replay  # noqa: E402

TASK = ROOT / "tasks" / "towel_picking.prim"
HANDS = {"fig6_minimal": ROOT / "hand_profiles" / "fig6_minimal.toml",
         "yaskawa_4f": ROOT / "hand_profiles" / "yaskawa_4f.toml"}


def overhead(p: Plan, seed: int) -> dict[str, Any]:
    """`replay.overhead` of one episode, with `breakdown`'s split per tick."""
    return {**replay.overhead(p, seed), **breakdown(p, seed)}


def breakdown(p: Plan, seed: int) -> dict[str, float]:
    """Per tick: mj_step, backend, interpreter (us), from an instrumented episode."""
    from primdsl.runtime.interpreter import run_program

    be = replay.backend(p, seed, time_physics=True)
    acc = [0.0]
    for name in ("step", "force", "position", "command"):
        f = getattr(be, name)

        def timed(*a, _f=f):
            t0 = time.perf_counter()
            out = _f(*a)
            acc[0] += time.perf_counter() - t0
            return out

        setattr(be, name, timed)
    r = run_program(p.program, be, wall_limit=120.0)
    n = max(1, r.ticks)
    backend = acc[0] - be.physics_wall
    return {"mj_step_us": be.physics_wall / n * 1e6, "backend_us": backend / n * 1e6,
            "interpreter_us": (r.wall - acc[0]) / n * 1e6}


def _gap_error(r: TrialResult) -> float | None:
    gap = r.values.get("gap_z")
    truth = r.marks[0].truth.get("top_gap_z") if r.marks else None
    return gap - truth if gap is not None and truth is not None else None


def measure(hand: str, trials: int = 200, seed: int = 0, overhead_seeds: int = 5, progress: bool = False) -> dict:
    p = plan(TASK, HANDS.get(hand, hand))
    if p.problem is not None:
        raise SystemExit(f"bench/towel.py: {p.message}: {p.mapping.unmet if p.mapping else p.diagnostics}")
    cpu: list[float] = []
    mark = [time.process_time()]

    def each(i: int, r: TrialResult) -> None:
        now = time.process_time()
        cpu.append(now - mark[0])
        mark[0] = now
        if progress and (not r.success or (i + 1) % 20 == 0):
            state = "ok" if r.success else f"{r.failure} at {r.state} ({r.where}): {r.detail}"
            print(f"  {hand} trial {i + 1}/{trials} seed {r.seed}: {state}", file=sys.stderr, flush=True)

    load0 = os.getloadavg()[0]
    s = run_trials(p, seed, trials, on_trial=each)
    load1 = os.getloadavg()[0]
    n, k = s.trials, s.successes
    lo, hi = wilson(k, n)
    res = s.results
    moved = [r.measures.get("lower_moved_max", math.nan) for r in res]
    rises = [r.measures.get("top_rise", math.nan) for r in res if r.success]
    gaps = [g for g in (_gap_error(r) for r in res) if g is not None]
    ov = [overhead(p, seed + i) for i in range(overhead_seeds)]
    tot = lambda key: sum(o[key] for o in ov)  # noqa: E731
    ticks = tot("ticks") if ov else 0
    return {
        "task": s.task, "hand": s.hand, "scene": s.scene, "trials": n, "successes": k,
        "success_rate": k / n, "ci95": [lo, hi], "failures": s.failures,
        "failed": [{"seed": r.seed, "failure": r.failure, "state": r.state, "where": r.where, "detail": r.detail}
                   for r in res if not r.success],
        "wall_s_per_trial": s.mean("wall_s"), "wall_s_max": max(r.wall_s for r in res),
        "cpu_s_per_trial": statistics.mean(cpu), "cpu_s_max": max(cpu),
        "sim_s_per_trial": s.mean("sim_s"), "load_average": [load0, load1],
        "margins": {"lower_moved_max_mm": 1e3 * max(moved), "lower_moved_mean_mm": 1e3 * statistics.mean(moved),
                    "top_rise_min_mm": 1e3 * min(rises) if rises else math.nan,
                    "gap_error_mean_mm": 1e3 * statistics.mean(gaps) if gaps else math.nan,
                    "gap_error_abs_max_mm": 1e3 * max(abs(g) for g in gaps) if gaps else math.nan},
        "overhead": {"seeds": overhead_seeds,
                     "in_run_ratio": tot("timed_wall") / tot("mj_step_in_run") if ov else math.nan,
                     "replay_ratio": tot("run_wall") / tot("replay_wall") if ov else math.nan,
                     "tick_us": (tot("run_wall") - tot("replay_wall")) / ticks * 1e6 if ov else math.nan,
                     "mj_step_us": tot("replay_wall") / ticks * 1e6 if ov else math.nan,
                     "breakdown_us": {key: sum(o[key] * o["ticks"] for o in ov) / ticks if ov else math.nan
                                      for key in ("mj_step_us", "backend_us", "interpreter_us")},
                     "replay_drift_max": max(o["replay_drift"] for o in ov) if ov else math.nan,
                     "per_seed": ov},
    }


def text(m: dict) -> str:
    g, ov, b = m["margins"], m["overhead"], m["overhead"]["breakdown_us"]
    fails = "; ".join(f"seed {f['seed']} {f['failure']} at {f['state']} ({f['where']}): {f['detail']}" for f in m["failed"])
    return "\n".join([
        f"{m['task']} on {m['hand']} in {m['scene']}: {m['successes']}/{m['trials']} = {100 * m['success_rate']:.1f} % "
        f"(95 % Wilson {100 * m['ci95'][0]:.1f}-{100 * m['ci95'][1]:.1f} %)",
        f"  failures: {m['failures'] or 'none'}" + (f" -- {fails}" if fails else ""),
        f"  per trial: sim {m['sim_s_per_trial']:.2f} s, wall {m['wall_s_per_trial']:.2f} s (max {m['wall_s_max']:.2f} s), "
        f"cpu {m['cpu_s_per_trial']:.2f} s (max {m['cpu_s_max']:.2f} s); load average "
        f"{m['load_average'][0]:.1f} -> {m['load_average'][1]:.1f} on {os.cpu_count()} cores",
        f"  margins: lower towels moved at most {g['lower_moved_max_mm']:.2f} mm (mean {g['lower_moved_mean_mm']:.2f}; "
        f"limit 5), top towel rose at least {g['top_rise_min_mm']:.0f} mm (limit 50); gap error mean "
        f"{g['gap_error_mean_mm']:+.2f} mm, worst {g['gap_error_abs_max_mm']:.2f} mm",
        f"  controller + interpreter over bare mj_step ({ov['seeds']} episodes): run / bare replay = "
        f"{ov['replay_ratio']:.3f}, run / mj_step in the run = {ov['in_run_ratio']:.3f}; {ov['tick_us']:.1f} us per "
        f"tick over {ov['mj_step_us']:.1f} us of mj_step (replay drift {ov['replay_drift_max']:.1e})",
        f"  per tick (instrumented run): mj_step {b['mj_step_us']:.1f} us, backend {b['backend_us']:.1f} us, "
        f"interpreter {b['interpreter_us']:.1f} us",
    ])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--hand", action="append", help="a profile name or path (default: both hands)")
    ap.add_argument("--overhead-seeds", type=int, default=5)
    ap.add_argument("--format", choices=("text", "json"), default="text")
    ap.add_argument("--out", type=Path, help="also write the JSON here")
    ap.add_argument("--quick", action="store_true", help="10 trials, 2 overhead episodes")
    a = ap.parse_args(argv)
    if a.quick:
        a.trials, a.overhead_seeds = 10, 2
    hands = a.hand or list(HANDS)
    ms = [measure(h, a.trials, a.seed, a.overhead_seeds, progress=a.format == "text") for h in hands]
    if a.out:
        a.out.write_text(json.dumps(ms, indent=2) + "\n", encoding="utf-8")
    print(json.dumps(ms, indent=2) if a.format == "json" else "\n".join(text(m) for m in ms))
    return 0 if all(m["success_rate"] >= 0.99 for m in ms) else 1


if __name__ == "__main__":
    sys.exit(main())
