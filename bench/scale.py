"""Scaling of the engines: trials per second with 1 and 2 workers on the local engine and
on a local Ray (3 logical CPUs, so that the 1- and the 2-actor engine stay up together;
an idle actor uses no CPU), on the same cap seeds; the script writes `bench/scale.json`.

    python bench/scale.py [--trials N] [--rounds R] [--out bench/scale.json]

Each engine is opened once and warmed up (its workers have built the plan) before it is
timed, so the numbers are the steady cost per trial, not the start of a pool or of Ray
(that is reported apart: ``ray_start_s``). The rounds interleave the four cells (local 1,
local 2, ray 1, ray 2) and each cell keeps its best round (the machine's two cores are
shared; the load average is recorded before and after). Ratios:

* ``ray_cost_ratio_1`` / ``ray_cost_ratio_2``: wall per trial on Ray over local, with 1
  and 2 workers (the bar: at most 1.1);
* ``speedup_local`` / ``speedup_ray``: trials per second with 2 workers over 1 (the bar:
  at least 1.8);
* ``same_outcomes``: every cell gave the same per-trial outcomes.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from primdsl.sim.engines import Job, open_engine, spec_of  # noqa: E402
from primdsl.sim.run import plan  # noqa: E402

TIMING = {"wall_s", "physics_s", "run_s"}


def _load() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]


def _outcomes(results: dict[int, Any]) -> list[dict[str, Any]]:
    return [{k: v for k, v in results[s].to_dict().items() if k not in TIMING} for s in sorted(results)]


def _timed(eng: Any, spec: Any, seeds: list[int]) -> tuple[float, dict[int, Any]]:
    got: dict[int, Any] = {}
    t0 = time.perf_counter()
    eng.run([Job(s, spec, s) for s in seeds], lambda job, r: got.__setitem__(job.seed, r))
    return time.perf_counter() - t0, got


def measure(trials: int = 16, rounds: int = 3, seed: int = 100) -> dict[str, Any]:
    import ray

    p = plan(ROOT / "tasks" / "childproof_cap.prim", ROOT / "hand_profiles" / "utah_mit.toml")
    spec = spec_of(p, None, wall_limit=60.0)
    seeds = list(range(seed, seed + trials))
    load_before = _load()
    t0 = time.perf_counter()
    ray.init(num_cpus=3, include_dashboard=False, log_to_driver=False, logging_level="ERROR")  # 1 + 2 actors
    ray_start = time.perf_counter() - t0
    engines = {("local", 1): open_engine("local", 1), ("local", 2): open_engine("local", 2),
               ("ray", 1): open_engine("ray", 1), ("ray", 2): open_engine("ray", 2)}
    warm = list(range(seed - 2, seed))
    for eng in engines.values():  # workers started, plans built, caches warm
        _timed(eng, spec, warm)
    best: dict[tuple[str, int], float] = {}
    outcomes: dict[tuple[str, int], list[dict[str, Any]]] = {}
    walls: dict[str, list[float]] = {}
    try:
        for _ in range(rounds):
            for key, eng in engines.items():
                wall, got = _timed(eng, spec, seeds)
                walls.setdefault(f"{key[0]}_{key[1]}", []).append(round(wall, 3))
                best[key] = min(best.get(key, wall), wall)
                outcomes[key] = _outcomes(got)
    finally:
        for eng in engines.values():
            eng.close()
        ray.shutdown()
    per = {f"{e}_{w}": round(best[(e, w)] / trials, 4) for e, w in best}
    return {
        "trials": trials, "rounds": rounds, "seeds": [seeds[0], seeds[-1]], "cpus": os.cpu_count(),
        "load_before": load_before, "load_after": _load(), "ray_start_s": round(ray_start, 2),
        "wall_per_trial_s": per, "walls_s": walls,
        "ray_cost_ratio_1": round(best[("ray", 1)] / best[("local", 1)], 3),
        "ray_cost_ratio_2": round(best[("ray", 2)] / best[("local", 2)], 3),
        "speedup_local": round(best[("local", 1)] / best[("local", 2)], 3),
        "speedup_ray": round(best[("ray", 1)] / best[("ray", 2)], 3),
        "same_outcomes": len({json.dumps(o) for o in outcomes.values()}) == 1,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=16)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "bench" / "scale.json"))
    args = ap.parse_args(argv)
    m = measure(args.trials, args.rounds)
    text = json.dumps(m, indent=2)
    print(text)
    if args.out != "-":
        Path(args.out).write_text(text + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
