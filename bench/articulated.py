"""Articulated hands against their targets: success, press force error, controller cost.

    python bench/articulated.py [--quick] [--trials N] [--seed S] [--cells NAME,...] [--jobs K]
                                [--out bench/results.md] [--json bench/articulated.json]

* ``success``: per (task, MJCF hand) cell, trials with ``--tip-sensors`` (seeds from 0):
  successes, rate and the 95 % Wilson interval, failures by class (with the program state
  where they happened), and how many trials had contacts no sensor saw (with the largest
  such force and its body). Targets: the cap on the Allegro and on the Shadow hand
  >= 95 %, the towel on the Allegro >= 90 %.
* ``press``: per shipped hand and control period (1 ms, 2 ms), a fingertip touches a table
  and is switched to a 2.5 N force command (the probe scene, the tests' press): the largest
  and the mean error of the sensed force after 30 ms, relative to the command (target
  <= 5 %), and when the error first stays within 10 %.
* ``overhead``: `bench/run.py`'s ``sim_overhead_ratio_cap_articulated`` (interpreted
  episode / bare mj_step replay of its controls, the cap on the Allegro; target <= 2.0).

A full run replaces the section between ``<!-- articulated -->`` and ``<!-- /articulated -->``
of bench/results.md (appended when absent; bench/run.py keeps the section when it rewrites
the file) and writes bench/articulated.json; ``--quick`` (20 trials per cell, one overhead
seed), ``--trials``, ``--seed`` or ``--cells`` write into the bench folder's ``out`` directory
instead. ``--cells`` runs a subset of the success cells (``cap-allegro``, ``cap-shadow``,
``towel-allegro``; the press and the overhead are measured only with every cell), ``--seed``
the first seed of each cell (default 0).
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from primdsl.sim.run import plan, simulator_version, wilson  # noqa: E402
from primdsl.sim.sweep import run_trials  # noqa: E402

ALLEGRO = "hand_profiles/models/wonik_allegro/right_hand.xml"
SHADOW = "hand_profiles/models/shadow_hand/right_hand.xml"
CELLS = [("childproof_cap", ALLEGRO, 0.95), ("childproof_cap", SHADOW, 0.95), ("towel_picking", ALLEGRO, 0.90)]
#: --cells names, in CELLS order
CELL_NAMES = ("cap-allegro", "cap-shadow", "towel-allegro")
START, END = "<!-- articulated -->", "<!-- /articulated -->"


def success_cell(task: str, hand: str, trials: int, jobs: int, seed: int = 0) -> dict[str, Any]:
    p = plan(ROOT / "tasks" / f"{task}.prim", ROOT / hand, tip_sensors=True)
    if p.problem is not None:
        return {"error": p.message}
    s = run_trials(p, seed, trials, jobs=jobs)
    n, k = s.trials, s.successes
    lo, hi = wilson(k, n)
    where: dict[str, dict[str, int]] = {}
    for r in s.results:
        if not r.success:
            w = where.setdefault(r.failure or "?", {})
            key = r.state or (r.physics or "physics")
            w[key] = w.get(key, 0) + 1
    unseen = [r for r in s.results if r.unseen]
    worst = max((c for r in unseen for c in r.unseen), key=lambda c: c["max_force"], default=None)
    return {"trials": n, "successes": k, "rate": round(k / n, 4), "ci95": [round(lo, 4), round(hi, 4)],
            "failures": s.failures, "where": where, "unclassified": len(s.unclassified()),
            "unseen_trials": len(unseen), "unseen_worst": worst, "overhead_ratio": round(s.overhead_ratio, 3),
            "wall_s_per_trial": round(s.mean("wall_s"), 3), "sim_s_per_trial": round(s.mean("sim_s"), 3),
            "sweep_s": round(s.elapsed, 1),
            "simulated_hand": {**s.simulated_hand, "model": hand}}  # the path relative to the tree


def press(hand: str, cp: float, force: float = 2.5) -> dict[str, Any]:
    import numpy as np

    from primdsl.backend import AxisCommand
    from primdsl.hands import import_mjcf
    from primdsl.sim.articulated.backend import ArticulatedBackend
    from primdsl.sim.scene import SimFinger, SimHand
    from primdsl.sim.scenes.probe import ProbeScene

    scene = ProbeScene(palm=(0.0, 0.0, 0.10), wall_x=0.3, table_z=0.02, sensor_noise=0.01)
    fingers = (SimFinger("f1", "ff", ("x", "y", "z"), (0.03, 0.0, -0.06)),
               SimFinger("f2", "mf", ("x", "y", "z"), (-0.03, 0.0, -0.06)))
    joints = {f.name: f.joints for f in import_mjcf(ROOT / hand).fingers}
    be = ArticulatedBackend(scene, SimHand("h", fingers), ROOT / hand, joints, 0, control_period=cp, tip_sensors=True)
    be.start()
    z0 = be.position("f1")[2]
    be.command("f1", "z", AxisCommand("p", position=z0, velocity=-0.02, goal=0.025))
    for _ in range(int(1.5 / cp)):
        be.step()
        if be.force("f1")[2] < -0.2:
            break
    be.command("f1", "z", AxisCommand("f", force=-force))
    raw = []
    adr = int(be.model.sensor(be.layout.tip_sensors["f1"]).adr[0]) + 1
    for _ in range(int(0.3 / cp)):
        be.step()
        raw.append(-float(be.data.sensordata[adr + 2]))  # noise-free, to judge the controller
    f = np.array(raw)
    t = np.arange(1, len(f) + 1) * cp
    after = f[t > 0.030]
    err = np.abs(f - force) / force
    inside = next((float(t[i]) for i in range(len(f)) if (err[i:] <= 0.10).all()), None)
    return {"hand": hand, "control_period_s": cp, "command_N": force,
            "max_error_after_30ms": round(float(np.abs(after - force).max() / force), 4),
            "mean_error_after_30ms": round(float(abs(after.mean() - force) / force), 4),
            "within_10pct_from_s": inside}


def section(m: dict[str, Any]) -> str:
    lines = [START, "", "## Articulated hands (MJCF models, task-space hybrid control)", "",
             f"Generated by `python bench/articulated.py{(' ' + m['args']) if m.get('args') else ''}` on {m['date']} "
             f"({m['wall_s']} s, {m.get('simulator', 'mujoco')}). Trials with `--tip-sensors`, seeds from {m.get('seed', 0)}.", "",
             "| task | hand | trials | successes | rate | 95 % Wilson | target | failures (where) | unseen contacts |",
             "|---|---|---:|---:|---:|---|---:|---|---|"]
    for c in m["success"]:
        r = c["result"]
        if "error" in r:
            lines.append(f"| {c['task']} | {c['hand']} | - | - | - | - | {c['target']:.0%} | {r['error']} | - |")
            continue
        fails = "; ".join(f"{cls} {n} ({', '.join(f'{w} {k}' for w, k in r['where'].get(cls, {}).items())})"
                          for cls, n in r["failures"].items()) or "none"
        worst = r["unseen_worst"]
        unseen = f"{r['unseen_trials']} trials" + (f", up to {worst['max_force']:.1f} N on {worst['body']}" if worst else "")
        ok = "reached" if r["ci95"][0] >= c["target"] else ("rate reached" if r["rate"] >= c["target"] else "NOT reached")
        lines.append(f"| {c['task']} | {Path(c['hand']).parent.name} | {r['trials']} | {r['successes']} | {r['rate']:.1%} | "
                     f"{r['ci95'][0]:.1%}-{r['ci95'][1]:.1%} | {c['target']:.0%} ({ok}) | {fails} | {unseen} |")
    if m["press"]:
        lines += ["", "| press | control period | max error after 30 ms | mean error after 30 ms | within 10 % from | target |",
                  "|---|---:|---:|---:|---:|---|"]
    for pr in m["press"]:
        ok = "reached" if pr["max_error_after_30ms"] <= 0.05 else "NOT reached"
        inside = f"{1000 * pr['within_10pct_from_s']:.0f} ms" if pr["within_10pct_from_s"] is not None else "never"
        lines.append(f"| {Path(pr['hand']).parent.name}, {pr['command_N']} N | {1000 * pr['control_period_s']:.0f} ms | "
                     f"{pr['max_error_after_30ms']:.1%} | {pr['mean_error_after_30ms']:.1%} | {inside} | <= 5 % ({ok}) |")
    o = m["overhead"]
    if "ratio" in o:
        ok = "reached" if o["ratio"] <= 2.0 else "NOT reached"
        lines += ["", f"`sim_overhead_ratio_cap_articulated` = {o['ratio']:.2f} (target <= 2.0: {ok}): interpreted "
                  f"episode / bare mj_step replay, the cap on the Allegro, seeds {o['seeds']}: "
                  f"{o['mj_step_us_per_tick']:.1f} us of physics and {o['controller_us_per_tick']:.1f} us of "
                  f"interpreter and controller per 1 ms tick."]
    lines += ["", END, ""]
    return "\n".join(lines)


def write_section(path: Path, text: str) -> None:
    old = path.read_text(encoding="utf-8") if path.exists() else ""
    if START in old and END in old:
        head, rest = old.split(START, 1)
        tail = rest.split(END, 1)[1].lstrip("\n")
        new = head + text + tail
    else:
        new = old.rstrip("\n") + "\n\n" + text
    path.write_text(new, encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--trials", type=int, default=None)
    ap.add_argument("--seed", type=int, default=0, help="the first seed of each cell")
    ap.add_argument("--cells", default=",".join(CELL_NAMES),
                    help=f"the success cells to run, comma-separated ({', '.join(CELL_NAMES)})")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", type=Path, help="the Markdown report whose section is replaced")
    ap.add_argument("--json", type=Path, help="the JSON of the numbers")
    a = ap.parse_args(argv)
    cells = [c.strip() for c in a.cells.split(",") if c.strip()]
    unknown = [c for c in cells if c not in CELL_NAMES]
    if unknown or not cells:
        ap.error(f"unknown cell {unknown[0] if unknown else a.cells!r}; cells: {', '.join(CELL_NAMES)}")
    every = len(set(cells)) == len(CELL_NAMES)
    full = not a.quick and a.trials is None and a.seed == 0 and every
    folder = ROOT / "bench" / ("" if full else "out")
    folder.mkdir(parents=True, exist_ok=True)
    a.out = a.out or folder / "results.md"
    a.json = a.json or folder / "articulated.json"
    n = a.trials or (20 if a.quick else 200)
    t0 = time.perf_counter()
    m: dict[str, Any] = {"quick": a.quick, "date": time.strftime("%Y-%m-%d %H:%M"), "seed": a.seed,
                         "simulator": simulator_version(),
                         "args": " ".join(sys.argv[1:] if argv is None else argv),
                         "success": [], "press": []}
    for name, (task, hand, target) in zip(CELL_NAMES, CELLS):
        if name not in cells:
            continue
        print(f"[{time.strftime('%H:%M:%S')}] {task} on {hand}: {n} trials", file=sys.stderr, flush=True)
        r = success_cell(task, hand, n, a.jobs, a.seed)
        print(f"  {r.get('successes')}/{r.get('trials')} {r.get('failures', r.get('error'))}", file=sys.stderr, flush=True)
        m["success"].append({"task": task, "hand": hand, "target": target, "result": r})
    m["overhead"] = {}
    if every:
        for hand in (ALLEGRO, SHADOW):
            for cp in (0.001, 0.002):
                m["press"].append(press(hand, cp))
        from run import sim_overhead

        print(f"[{time.strftime('%H:%M:%S')}] overhead", file=sys.stderr, flush=True)
        m["overhead"] = sim_overhead("childproof_cap", ALLEGRO, [0] if a.quick else [0, 1, 2], tip_sensors=True)
    m["wall_s"] = round(time.perf_counter() - t0, 1)
    write_section(a.out, section(m))
    a.json.write_text(json.dumps(m, indent=2) + "\n", encoding="utf-8")
    print(section(m))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
