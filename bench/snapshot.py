"""A snapshot of what primdsl does, for checking that a refactoring changes nothing.

    python bench/snapshot.py OUT_DIR [--seeds N] [--no-sim]
    diff -r BEFORE_DIR AFTER_DIR

Writes into OUT_DIR, one file each: every task's program (`tasks/*.prim`) as JSON, as the
listing and as p/f tables, unmapped and on every shipped hand profile it is feasible on;
what `primdsl compile --format json` prints of it (program, IR, table);
its dry run with every story; and, for the two seed tasks on their hands
(towel_picking on fig6_minimal, childproof_cap on utah_mit), seeds 0..N-1 without and
with the default fault profile: each trial's outcome, measures and sensed values (wall
times left out) and the SHA-256 of its per-tick trace.
"""
from __future__ import annotations

import argparse
import hashlib
import io
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import primdsl  # noqa: E402

SIM = {"towel_picking": "fig6_minimal", "childproof_cap": "utah_mit"}


def _write(path: Path, text: str) -> None:
    path.write_text(text.replace(str(ROOT) + "/", ""))  # spans name files relative to the tree


def programs(out: Path) -> None:
    hands = sorted(p.stem for p in (ROOT / "hand_profiles").glob("*.toml"))
    for task in sorted((ROOT / "tasks").glob("*.prim")):
        doc = primdsl.load(task)
        for hand in [None, *hands]:
            prog, diags = primdsl.compile(doc, hand=None if hand is None else ROOT / "hand_profiles" / f"{hand}.toml")
            tag = f"{task.stem}.{hand or 'nohand'}"
            if prog is None:
                _write(out / f"{tag}.diags", "\n".join(sorted(d.code for d in diags)) + "\n")
                continue
            _write(out / f"{tag}.json", primdsl.program_json(prog))
            _write(out / f"{tag}.txt", primdsl.program_text(prog))
            _write(out / f"{tag}.tables", primdsl.program_tables(prog))
        stories = sorted((ROOT / "tasks" / "stories" / task.stem).glob("*.toml"))
        for story in [None, *stories]:
            dry, _ = primdsl.dry_run(doc, story)
            if dry is not None:
                d = dry.to_dict()
                d.pop("wall", None)  # wall time
                _write(out / f"{task.stem}.dry.{story.stem if story else 'default'}.json",
                       json.dumps(d, indent=1, sort_keys=True, default=str))


def cli(out: Path) -> None:
    """What `primdsl compile --format json --emit E` prints of each task, run from the tree's root."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    for task in sorted((ROOT / "tasks").glob("*.prim")):
        for emit in ("program", "ir", "table"):
            run = subprocess.run([sys.executable, "-m", "primdsl", "compile", f"tasks/{task.name}", "--format", "json",
                                  "--emit", emit], cwd=ROOT, env=env, capture_output=True, text=True)
            _write(out / f"cli.{task.stem}.{emit}.json", run.stdout + run.stderr + f"exit {run.returncode}\n")


def trials(out: Path, seeds: int) -> None:
    from primdsl.sim.faults import load_profiles
    from primdsl.sim.run import plan, run_trial

    fault_profiles = load_profiles()
    for task, hand in SIM.items():
        p = plan(ROOT / "tasks" / f"{task}.prim", ROOT / "hand_profiles" / f"{hand}.toml")
        for profile in ("none", "default"):
            rows = []
            for seed in range(seeds):
                buf = io.StringIO()
                r = run_trial(p, seed, trace=buf, faults=fault_profiles[profile] if profile != "none" else None)
                rows.append({"seed": seed, "success": r.success, "failure": r.failure, "sim_s": r.sim_s,
                             "state": r.state, "where": r.where, "program_failure": r.program_failure,
                             "physics": r.physics, "detail": r.detail, "measures": r.measures,
                             "values": r.values, "entered": r.entered,
                             "trace_sha256": hashlib.sha256(buf.getvalue().encode()).hexdigest()})
                print(task, profile, seed, r.success, r.failure, flush=True)
            _write(out / f"trials.{task}.{hand}.{profile}.json", json.dumps(rows, indent=1, sort_keys=True))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--no-sim", action="store_true")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    programs(a.out)
    cli(a.out)
    if not a.no_sim:
        trials(a.out, a.seeds)


if __name__ == "__main__":
    main()
