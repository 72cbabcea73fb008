"""What a long dry run costs: 600 s of simulated time (600,000 periods of 1 ms) on the
scripted backend, the way `primdsl dryrun` runs it (a backend that follows ramps) and
the way it ran before (a backend that holds what it gets: the interpreter sends every
moving axis every period), in one run so that the ratio is what counts.

    python bench/dryrun_cost.py [--seconds 600]

Cases: a grasp whose completion never comes (nothing moves), a guarded move that never
touches (one axis moves the whole time), and the towel task's Search stroking for the
whole run (a moving axis, a search profile and the interpreter's search activity).
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from primdsl import api
from primdsl.runtime import ScriptedBackend, Story, default_story, run_program
from primdsl.runtime.scripted import Reading

ROOT = Path(__file__).resolve().parents[1]

HEAD = "finger a\nfinger b\nface 1 normal (0, -1, 0)\nface 2 normal (0, 1, 0)\nface 3 normal (0, 0, 1)\n"
GRASP = "state grip {\n    Grasp12(a, b)\n    set Grasp {\n        force = 2 N\n        acquire = false\n    }\n"
CASES = {
    "idle grasp": ("task idle\n" + HEAD + GRASP + "    timeout 1000 s -> slow\n}\nfailure slow\n",
                   [Reading("grip", "b", (0.0, 0.0, 0.0))]),
    "guarded move": ("task guarded\n" + HEAD + GRASP + "}\ntransition grip -> up {\n"
                     "    touch a on 3 speed 1 mm/s until force(a, 3) > 0.5 N\n    timeout 1000 s -> slow\n}\n"
                     "state up {\n    Press3(a)\n}\nfailure slow\n",
                     [Reading("grip->up", "a", (0.0, 0.0, 0.0))]),
}


def towel_case() -> tuple[str, list]:
    text = (ROOT / "tasks" / "towel_picking.prim").read_text(encoding="utf-8")
    text = text.replace("timeout 10 s -> gap_missed", "timeout 1000 s -> gap_missed")
    text = text.replace("stroke = 60 mm", "stroke = 6000 mm").replace("speed = v_stroke", "speed = 1 mm/s")
    return text, []


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=600.0, help="simulated seconds (the dryrun limit is 600)")
    args = ap.parse_args()
    cases = dict(CASES)
    cases["towel search"] = towel_case()
    print(f"{'case':14s} {'periods':>8s} {'ramps s':>8s} {'holding s':>10s} {'ratio':>6s}  outcome")
    for name, (text, readings) in cases.items():
        doc = api.loads(text)
        assert doc.ok, doc.render()
        program, diags = api.lower_document(doc)
        assert program is not None, api.render(diags)
        story = default_story(program).merged(Story(name="never", readings=readings)) if readings else default_story(program)
        walls, results = {}, {}
        for ramps in (True, False):
            backend = ScriptedBackend(program.fingers, story, control_period=0.001, ramps=ramps)
            t0 = time.perf_counter()
            results[ramps] = run_program(program, backend, max_time=args.seconds)
            walls[ramps] = time.perf_counter() - t0
        r = results[True]
        same = [(t.source, t.target, t.reason) for t in r.transitions] == \
            [(t.source, t.target, t.reason) for t in results[False].transitions]
        print(f"{name:14s} {r.ticks:8d} {walls[True]:8.2f} {walls[False]:10.2f} {walls[False] / walls[True]:6.1f}  "
              f"{r.failure or 'goal'} at {r.state}" + ("" if same else "  (the two runs differ!)"))


if __name__ == "__main__":
    main()
