"""Per-seed outcomes of the success table's six rig cells, recorded and compared.

    python bench/outcomes.py record OUT.json [--trials 200] [--jobs 2]
    python bench/outcomes.py compare BEFORE.json AFTER.json

`record` runs `primdsl run --format json` for the childproof cap on utah_mit and the towel
on fig6_minimal and yaskawa_4f, each without and with the default faults (seeds 0 to
trials - 1), and keeps each trial's record without its wall-clock fields. `compare` says
per cell how many succeed before and after, how many records are identical, for every
seed whose verdict, failure class or final state changed what it was and what it is,
how far the trials' simulated durations moved (how many, the largest and the median
change), and how many records differ in each other field (a sensed value in its last
digit). This is how a change to the controller or the backend shows that the
outcomes are the same, or which seeds moved and how.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CELLS = [("childproof_cap", "utah_mit"), ("towel_picking", "fig6_minimal"), ("towel_picking", "yaskawa_4f")]
FAULTS = ("none", "default")
WALL = ("wall_s", "physics_s", "run_s")  # the machine's, not the outcome's
MAIN = ("success", "failure", "state")  # what a changed outcome is


def record(out: Path, trials: int, jobs: int) -> None:
    cells = {}
    for task, hand in CELLS:
        for faults in FAULTS:
            name = f"{task}/{hand}/{faults}"
            print(f"{name}: {trials} trials", file=sys.stderr)
            proc = subprocess.run(
                [sys.executable, "-m", "primdsl", "run", str(ROOT / "tasks" / f"{task}.prim"), "--hand", hand,
                 "--trials", str(trials), "-j", str(jobs), "--faults", faults, "--format", "json", "--no-progress"],
                capture_output=True, text=True, cwd=ROOT)
            if not proc.stdout.strip():
                raise SystemExit(f"{name}: primdsl run gave no JSON (exit {proc.returncode}): {proc.stderr[-500:]}")
            rows = json.loads(proc.stdout)["results"]
            cells[name] = [{k: v for k, v in r.items() if k not in WALL} for r in rows]
    out.write_text(json.dumps(cells, indent=1, sort_keys=True), encoding="utf-8")
    print(f"wrote {out}", file=sys.stderr)


def compare(before: Path, after: Path) -> int:
    a_cells = json.loads(before.read_text(encoding="utf-8"))
    b_cells = json.loads(after.read_text(encoding="utf-8"))
    changed_total = 0
    for name, a_rows in a_cells.items():
        b_rows = {r["seed"]: r for r in b_cells.get(name, [])}
        a_by = {r["seed"]: r for r in a_rows}
        ok_a = sum(1 for r in a_rows if r["success"])
        ok_b = sum(1 for r in b_rows.values() if r["success"])
        same = sum(1 for s, r in a_by.items() if b_rows.get(s) == r)
        fields: dict[str, int] = {}
        moved = []
        dt = []
        for s, r in sorted(a_by.items()):
            q = b_rows.get(s)
            if q is None:
                moved.append(f"  seed {s}: missing after")
                continue
            for k in set(r) | set(q):
                if r.get(k) != q.get(k):
                    fields[k] = fields.get(k, 0) + 1
            if r.get("sim_s") != q.get("sim_s"):
                dt.append(abs(q["sim_s"] - r["sim_s"]))
            if any(r.get(k) != q.get(k) for k in MAIN):
                moved.append(f"  seed {s}: " + ", ".join(
                    f"{k} {r.get(k)!r} -> {q.get(k)!r}" for k in MAIN if r.get(k) != q.get(k)))
        verdicts = sum(1 for s, r in a_by.items() if s in b_rows and b_rows[s]["success"] != r["success"])
        changed_total += verdicts
        dur = (f"{len(dt)} durations moved (largest {max(dt):.3f} s, median {sorted(dt)[len(dt) // 2]:.3f} s)"
               if dt else "no duration moved")
        print(f"{name}: {ok_a}/{len(a_rows)} -> {ok_b}/{len(b_rows)}; identical {same}/{len(a_rows)}; "
              f"verdicts changed {verdicts}; outcomes moved {len(moved)}; {dur}; fields differing {fields or 'none'}")
        for line in moved:
            print(line)
    return 1 if changed_total else 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record", help="run the six cells and keep their per-seed records")
    r.add_argument("out", type=Path)
    r.add_argument("--trials", type=int, default=200)
    r.add_argument("--jobs", type=int, default=2)
    c = sub.add_parser("compare", help="what changed between two recordings (exit 1 if a verdict did)")
    c.add_argument("before", type=Path)
    c.add_argument("after", type=Path)
    args = ap.parse_args(argv)
    if args.cmd == "record":
        record(args.out, args.trials, args.jobs)
        return 0
    return compare(args.before, args.after)


if __name__ == "__main__":
    raise SystemExit(main())
