"""The child-proof cap benchmark: the compiled task on the Utah/MIT profile, 200 trials.

    python bench/cap.py [--trials 200] [--seed 0] [--overhead-seeds 10] [--format text|json]
                        [--hand hand_profiles/utah_mit.toml] [--out bench/cap_results.json]

Measures, in one run:

* success over `--trials` randomised trials (seeds S..S+N-1) with the 95 % Wilson
  interval, the failure classes, and how many trials reported the cap free while it was
  still threaded (target: >= 99.5 % and none);
* the lift test's separation: the smallest ``f_rise`` the program sensed on a threaded
  cap and the largest on a free one (ground truth at the decision), against ``f_free``;
* controller overhead over bare mj_step of the same episode, two ways:
  ``in_run`` = wall time of `run_program` / the time spent inside mj_step during it
  (the backend's timer; the towel's number is computed the same way), and ``replay`` =
  wall time of `run_program` / the wall time of replaying that episode's recorded ctrl
  (and its actuator gain switches) with nothing but the scene's mechanism and mj_step (the episode is run
  twice more per seed, once to record, once replayed; the replay is checked to end where
  the run ended). Per-tick overhead in microseconds beside it.
"""
from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from primdsl.sim.run import plan, wilson  # noqa: E402
from primdsl.sim.sweep import run_trials  # noqa: E402

sys.path.insert(0, str(ROOT / "bench"))
from replay import overhead  # noqa: E402

TASK = ROOT / "tasks" / "childproof_cap.prim"
UTAH = ROOT / "hand_profiles" / "utah_mit.toml"


def measure(trials: int = 200, seed: int = 0, overhead_seeds: int = 10, hand: Path = UTAH,
            progress: bool = False) -> dict:
    p = plan(TASK, hand)
    if p.problem is not None:
        raise SystemExit(f"bench/cap.py: {p.message}: {p.mapping.unmet if p.mapping else p.diagnostics}")

    def each(i: int, r) -> None:
        if progress and (not r.success or (i + 1) % 20 == 0):
            state = "ok" if r.success else f"{r.failure} at {r.state} ({r.where}): {r.detail}"
            print(f"  trial {i + 1}/{trials} seed {r.seed}: {state}", file=sys.stderr, flush=True)

    s = run_trials(p, seed, trials, on_trial=each)
    n, k = s.trials, s.successes
    lo, hi = wilson(k, n)
    thr = [e["values"]["f_rise"] for r in s.results for e in r.lift_tests if e["stage"] != "free" and "f_rise" in e["values"]]
    fre = [e["values"]["f_rise"] for r in s.results for e in r.lift_tests if e["stage"] == "free" and "f_rise" in e["values"]]
    wrong = sum(1 for r in s.results for e in r.lift_tests if e["free"] and e["stage"] != "free")
    cycles = [len(r.lift_tests) for r in s.results]
    ov = [overhead(p, seed + i) for i in range(overhead_seeds)]
    tot = lambda key: sum(o[key] for o in ov)  # noqa: E731
    return {
        "task": s.task, "hand": s.hand, "scene": s.scene, "trials": n, "successes": k,
        "success_rate": k / n, "ci95": [lo, hi], "failures": s.failures,
        "reported_free_while_threaded": wrong,
        "wall_s_per_trial": s.mean("wall_s"), "sim_s_per_trial": s.mean("sim_s"),
        "wall_s_max": max(r.wall_s for r in s.results),
        "lift_test": {"f_free": s.params.get("f_free"), "threaded_min": min(thr) if thr else math.nan,
                      "threaded_mean": statistics.mean(thr) if thr else math.nan,
                      "free_max": max(fre) if fre else math.nan, "free_mean": statistics.mean(fre) if fre else math.nan,
                      "n_threaded": len(thr), "n_free": len(fre)},
        "lift_tests_per_trial": {"mean": statistics.mean(cycles), "max": max(cycles)},
        "sim_overhead_ratio_cap": tot("run_wall") / tot("replay_wall") if ov else math.nan,
        "overhead": {"seeds": overhead_seeds, "in_run_ratio": tot("timed_wall") / tot("mj_step_in_run") if ov else math.nan,
                     "replay_ratio": tot("run_wall") / tot("replay_wall") if ov else math.nan,
                     "tick_us": (tot("run_wall") - tot("replay_wall")) / tot("ticks") * 1e6 if ov else math.nan,
                     "mj_step_us": tot("replay_wall") / tot("ticks") * 1e6 if ov else math.nan,
                     "replay_drift_max": max(o["replay_drift"] for o in ov) if ov else math.nan,
                     "per_seed": ov},
    }


def text(m: dict) -> str:
    lt, ov = m["lift_test"], m["overhead"]
    lines = [
        f"{m['task']} on {m['hand']} in {m['scene']}: {m['successes']}/{m['trials']} = {100 * m['success_rate']:.1f} % "
        f"(95 % Wilson {100 * m['ci95'][0]:.1f}-{100 * m['ci95'][1]:.1f} %)",
        f"  failures: {m['failures'] or 'none'}; reported free while threaded: {m['reported_free_while_threaded']}",
        f"  per trial: sim {m['sim_s_per_trial']:.2f} s, wall {m['wall_s_per_trial']:.3f} s (max {m['wall_s_max']:.2f} s); "
        f"lift tests per trial mean {m['lift_tests_per_trial']['mean']:.1f}, max {m['lift_tests_per_trial']['max']}",
        f"  lift test f_rise: threaded min {lt['threaded_min']:.3f} N (mean {lt['threaded_mean']:.3f}, n {lt['n_threaded']}), "
        f"free max {lt['free_max']:.3f} N (mean {lt['free_mean']:.3f}, n {lt['n_free']}); f_free {lt['f_free']} N",
        f"  controller overhead over bare mj_step ({ov['seeds']} episodes): run / bare replay = {ov['replay_ratio']:.2f}, "
        f"run / mj_step in the run = {ov['in_run_ratio']:.2f}; {ov['tick_us']:.1f} us per tick over "
        f"{ov['mj_step_us']:.1f} us of physics (replay drift {ov['replay_drift_max']:.1e})",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--overhead-seeds", type=int, default=10)
    ap.add_argument("--hand", type=Path, default=UTAH)
    ap.add_argument("--format", choices=("text", "json"), default="text")
    ap.add_argument("--out", type=Path, help="also write the JSON here")
    ap.add_argument("--quick", action="store_true", help="20 trials, 3 overhead episodes")
    a = ap.parse_args(argv)
    if a.quick:
        a.trials, a.overhead_seeds = 20, 3
    m = measure(a.trials, a.seed, a.overhead_seeds, a.hand, progress=a.format == "text")
    if a.out:
        a.out.write_text(json.dumps(m, indent=2) + "\n", encoding="utf-8")
    print(json.dumps(m, indent=2) if a.format == "json" else text(m))
    ok = m["success_rate"] >= 0.995 and m["reported_free_while_threaded"] == 0
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
