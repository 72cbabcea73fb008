"""Success of the tasks the fingertips serve, after a change of the tip contact (the rig's or a scene's `rig_gains`).

    python bench/tip_success.py [--trials 200] [--json bench/tip_results.json]

Runs `primdsl run --trials N -j 2 --format json` for the towel on fig6_minimal and
yaskawa_4f and the cap on utah_mit, each clean and under the default fault profile, and
prints per cell successes, rate and its 95 % Wilson interval and the failure classes. The
target: every cell >= 99 %. With `--json` the cells and `bench/tip_contact.py`'s drops of
the towel's stroke (20 seeds per hand) are written there.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
CELLS = [("towel_picking", "yaskawa_4f"), ("towel_picking", "fig6_minimal"), ("childproof_cap", "utah_mit")]


def cell(task: str, hand: str, faults: str, trials: int) -> dict:
    cmd = [sys.executable, "-m", "primdsl", "run", str(ROOT / "tasks" / f"{task}.prim"), "--hand", hand,
           "--trials", str(trials), "-j", "2", "--faults", faults, "--format", "json", "--no-progress"]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    s = json.loads(p.stdout)
    return {"task": task, "hand": hand, "faults": faults, "trials": s["trials"], "successes": s["successes"],
            "rate": s["successes"] / s["trials"], "ci95": s.get("wilson") or s.get("ci95"),
            "failures": s.get("failures"), "wall_s": round(time.perf_counter() - t0, 1)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--json", type=Path, default=None)
    a = ap.parse_args(argv)
    out = {"cells": []}
    if a.json:
        import tip_contact

        out["drops"] = [tip_contact.measure(h, 20, 0) for h in ("fig6_minimal", "yaskawa_4f")]
        for m in out["drops"]:
            print(f"drops {m['hand']}: mean {m['mean_per_s']}/s, max {m['max_per_s']}/s over 20 seeds", flush=True)
    for task, hand in CELLS:
        for faults in ("none", "default"):
            c = cell(task, hand, faults, a.trials)
            out["cells"].append(c)
            print(f"{task} on {hand}, faults {faults}: {c['successes']}/{c['trials']} = {100 * c['rate']:.1f} % "
                  f"(95 % Wilson {c['ci95']}); failures {c['failures']}; {c['wall_s']} s", flush=True)
            if a.json:
                a.json.write_text(json.dumps(out, indent=1) + "\n")
    return 0 if all(c["rate"] >= 0.99 for c in out["cells"]) else 1


if __name__ == "__main__":
    raise SystemExit(main())
