"""Contact drops of the towel's Search stroke, counted from `primdsl run --trace`.

    python bench/tip_contact.py [--trials 20] [--seed 0] [--hand fig6_minimal ...] [--json FILE]

Runs `primdsl run tasks/towel_picking.prim --trace` per hand (two jobs) and, per seed, in the
state whose finger strokes (the one with a Search activity), counts the contacts that open:
the sensed contact force of the stroking finger falls below `OPEN` N (no contact: the
sensor's noise is about 0.01 N) from `CLOSED` N or more (in contact) since the last
opening; a force that hovers about `OPEN` in a gap, where the finger touches nothing, is
one opening, not many. Prints drops per second of stroke per seed and the mean and
maximum per hand. The target: at most 2 drops per second of stroke on every seed.
"""
from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TASK = ROOT / "tasks" / "towel_picking.prim"
OPEN = 0.05  # N: five times the sensor's noise
CLOSED = 0.1  # N: a fifth of the 0.5 N the finger pushes with
STROKE_STATE = "C"  # the Search state of tasks/towel_picking.prim
FINGER = "f2"


def drops(rows: list[dict]) -> dict[int, dict[str, float]]:
    """Per seed: the stroke's seconds, its drops and drops per second."""
    by_seed: dict[int, list[dict]] = {}
    for r in rows:
        if r["state"] == STROKE_STATE:
            by_seed.setdefault(r["seed"], []).append(r)
    out = {}
    for seed, rs in sorted(by_seed.items()):
        mags = [math.sqrt(sum(v * v for v in r[FINGER]["f"])) for r in rs]
        # from the first contact on: the stroke's approach to the face is not a drop
        first = next((i for i, m in enumerate(mags) if m >= CLOSED), len(mags))
        n, closed = 0, True
        for m in mags[first:]:
            if closed and m < OPEN:
                n, closed = n + 1, False
            elif m >= CLOSED:
                closed = True
        secs = max(rs[-1]["t"] - rs[first]["t"], 1e-9) if first < len(rs) else 0.0
        out[seed] = {"seconds": round(secs, 3), "drops": n, "per_s": round(n / secs, 2) if secs else 0.0}
    return out


def measure(hand: str, trials: int, seed: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        trace = Path(tmp) / "trace.jsonl"
        cmd = [sys.executable, "-m", "primdsl", "run", str(TASK), "--hand", hand, "--trials", str(trials),
               "--seed", str(seed), "-j", "2", "--trace", str(trace), "--no-progress", "-q", "--format", "json"]
        p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        summary = json.loads(p.stdout) if p.stdout.strip().startswith("{") else {}
        rows = [json.loads(line) for line in trace.read_text().splitlines() if line.strip()]
    d = drops(rows)
    rates = [v["per_s"] for v in d.values()]
    return {"hand": hand, "seeds": d, "mean_per_s": round(sum(rates) / len(rates), 2) if rates else None,
            "max_per_s": max(rates, default=None), "successes": summary.get("successes"), "trials": trials}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--hand", action="append", default=None)
    ap.add_argument("--json", type=Path, default=None)
    a = ap.parse_args(argv)
    ms = [measure(h, a.trials, a.seed) for h in (a.hand or ["fig6_minimal", "yaskawa_4f"])]
    for m in ms:
        print(f"{m['hand']}: {m['successes']}/{m['trials']} succeeded; contact drops per second of stroke: "
              f"mean {m['mean_per_s']}, max {m['max_per_s']}")
        print("  " + " ".join(f"{s}:{v['per_s']}" for s, v in m["seeds"].items()))
    if a.json:
        a.json.write_text(json.dumps(ms, indent=1) + "\n")
    return 0 if all(m["max_per_s"] is not None and m["max_per_s"] <= 2.0 for m in ms) else 1


if __name__ == "__main__":
    raise SystemExit(main())
