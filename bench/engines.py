"""Scaling of the engines: trials per second with 1 and 2 workers on the local engine and
on a local Ray (3 logical CPUs, so that the 1- and the 2-actor engine stay up together;
an idle actor uses no CPU), on the same cap seeds; the script writes `bench/engines.json`.

    python bench/engines.py [--trials N] [--rounds R] [--out FILE.json]

Each engine is opened once and warmed up (its workers have built the plan) before it is
timed, so the numbers are the steady cost per trial, not the start of a pool or of Ray
(that is reported apart: ``ray_start_s``). Each round runs the same seeds on the four
cells (local 1, local 2, ray 1, ray 2) one after the other, in an order rotated from
round to round; a ratio is taken within each round and the median over the rounds is
reported (the machine's two cores are shared: the load average is recorded each
round). A cell is 40 seeds by default: with 2 workers its last trial runs alone, which
costs half a trial per cell (about 8 % of a 12-seed cell, 2-3 % of a 40-seed one); a
user's sweep of hundreds of trials pays it once. Ratios:

* ``ray_cost_ratio_1`` / ``ray_cost_ratio_2``: wall per trial on Ray over local, with 1
  and 2 workers (the bar: at most 1.1);
* ``speedup_local`` / ``speedup_ray``: trials per second with 2 workers over 1 (the bar:
  at least 1.8);
* ``same_outcomes``: every cell gave the same per-trial outcomes;
* ``engine_overhead_per_trial_s``: what a cell spends per trial beyond the trials' own
  wall time (median over rounds);
* ``contention`` / ``speedup_bound``: how much longer a trial runs while two run at once
  than alone (the trials' own walls, 2 workers over 1), and so the most a second worker
  can give on this machine at that time (2 / contention), whatever the engine does.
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


CELLS = [("local", 1), ("local", 2), ("ray", 1), ("ray", 2)]


def measure(trials: int = 40, rounds: int = 5, seed: int = 100) -> dict[str, Any]:
    import statistics

    import ray

    p = plan(ROOT / "tasks" / "childproof_cap.prim", ROOT / "hand_profiles" / "utah_mit.toml")
    spec = spec_of(p, None, wall_limit=60.0)
    seeds = list(range(seed, seed + trials))
    load_before = _load()
    t0 = time.perf_counter()
    ray.init(num_cpus=3, include_dashboard=False, log_to_driver=False, logging_level="ERROR")  # 1 + 2 actors
    ray_start = time.perf_counter() - t0
    engines = {cell: open_engine(cell[0], cell[1]) for cell in CELLS}
    warm = list(range(seed - 2, seed))
    for eng in engines.values():  # workers started, plans built, caches warm
        _timed(eng, spec, warm)
    walls: dict[tuple[str, int], list[float]] = {cell: [] for cell in CELLS}
    inside: dict[tuple[str, int], list[float]] = {cell: [] for cell in CELLS}  # the trials' own walls
    outcomes: dict[tuple[str, int], list[dict[str, Any]]] = {}
    loads = []
    try:
        for k in range(rounds):
            order = CELLS[k % 4:] + CELLS[:k % 4]  # rotated, so that no cell always runs first
            for cell in order:
                wall, got = _timed(engines[cell], spec, seeds)
                walls[cell].append(wall)
                inside[cell].append(sum(r.wall_s for r in got.values()))
                outcomes[cell] = _outcomes(got)
            loads.append(_load()[0])
    finally:
        for eng in engines.values():
            eng.close()
        ray.shutdown()

    def ratios(a: tuple[str, int], b: tuple[str, int]) -> list[float]:
        return [x / y for x, y in zip(walls[a], walls[b])]

    pairs = {"ray_cost_ratio_1": ratios(("ray", 1), ("local", 1)),
             "ray_cost_ratio_2": ratios(("ray", 2), ("local", 2)),
             "speedup_local": ratios(("local", 1), ("local", 2)),
             "speedup_ray": ratios(("ray", 1), ("ray", 2))}
    best = {cell: min(w) for cell, w in walls.items()}
    # how much longer a trial runs while two run at once than alone: what the machine
    # allows a second worker (2 / contention), whatever the engine does
    contention = {e: statistics.median(a / b for a, b in zip(inside[(e, 2)], inside[(e, 1)])) for e in ("local", "ray")}
    return {
        "trials": trials, "rounds": rounds, "seeds": [seeds[0], seeds[-1]], "cpus": os.cpu_count(),
        "load_before": load_before, "load_per_round": loads, "load_after": _load(),
        "ray_start_s": round(ray_start, 2),
        "wall_per_trial_s": {f"{e}_{w}": round(best[(e, w)] / trials, 4) for e, w in CELLS},
        **{k: round(statistics.median(v), 3) for k, v in pairs.items()},
        "per_round": {k: [round(x, 3) for x in v] for k, v in pairs.items()},
        "walls_s": {f"{e}_{w}": [round(x, 3) for x in walls[(e, w)]] for e, w in CELLS},
        # what a cell spent per trial beyond the trials themselves (messages, scheduling,
        # and with 2 workers a worker idle at the end): (wall x workers - trials' walls) / trials
        "engine_overhead_per_trial_s": {
            f"{e}_{w}": round(statistics.median((x * w - y) / trials for x, y in zip(walls[(e, w)], inside[(e, w)])), 4)
            for e, w in CELLS},
        "same_outcomes": len({json.dumps(o) for o in outcomes.values()}) == 1,
        "contention": {e: round(c, 3) for e, c in contention.items()},
        "speedup_bound": {e: round(2 / c, 3) for e, c in contention.items()},
    }


BARS = {"ray_cost_ratio_1": ("<=", 1.1), "ray_cost_ratio_2": ("<=", 1.1), "speedup_local": (">=", 1.8),
        "speedup_ray": (">=", 1.8)}


def markdown(m: dict[str, Any]) -> str:
    """The ratios as a table (docs/scale.md), with the load they were taken under."""
    lines = ["| ratio | median | per round | bar |", "| --- | --- | --- | --- |"]
    for key, (op, bar) in BARS.items():
        ok = m[key] <= bar if op == "<=" else m[key] >= bar
        lines.append(f"| `{key}` | {m[key]:.3f} | {', '.join(f'{x:.2f}' for x in m['per_round'][key])} | "
                     f"{op} {bar} ({'met' if ok else 'not met'}) |")
    per = ", ".join(f"{k} {v:.3f} s" for k, v in m["wall_per_trial_s"].items())
    over = ", ".join(f"{k} {1000 * v:.0f} ms" for k, v in m.get("engine_overhead_per_trial_s", {}).items())
    if "speedup_bound" in m:
        lines.append(f"| `speedup_bound` | local {m['speedup_bound']['local']:.3f}, ray {m['speedup_bound']['ray']:.3f} | "
                     f"a trial ran {m['contention']['local']:.2f}x (local), {m['contention']['ray']:.2f}x (ray) as "
                     "long while two ran at once | what the machine allowed |")
    lines += ["", f"{m['trials']} seeds a cell and round, {m['rounds']} rounds; best wall per trial: {per}; "
              f"the engine's own cost per trial beyond the trial: {over or 'not measured'}; "
              f"same outcomes on every cell: {m['same_outcomes']}; a local Ray started in {m['ray_start_s']} s. "
              f"Load average (1 min) {m['load_before'][0]} before, {', '.join(map(str, m['load_per_round']))} "
              f"after each round ({m['cpus']} CPUs)."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=40, help="seeds per cell and round")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--out", default=str(ROOT / "bench" / "engines.json"))
    ap.add_argument("--markdown", metavar="FILE.json", help="print the table of a saved run and stop")
    args = ap.parse_args(argv)
    if args.markdown:
        print(markdown(json.loads(Path(args.markdown).read_text(encoding="utf-8"))))
        return 0
    m = measure(args.trials, args.rounds)
    text = json.dumps(m, indent=2)
    print(text)
    print(markdown(m))
    if args.out != "-":
        Path(args.out).write_text(text + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
