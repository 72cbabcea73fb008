"""Run the towel task with some of its lines rewritten (a variant in a temporary file):
success, simulated and CPU seconds per trial, margins, on a few seeds per hand.

    python bench/dev/towel_variant.py --seeds 0-9 \
        --sub 'param v_stroke = 20 mm/s=>param v_stroke = 25 mm/s'
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from primdsl.sim.run import plan, run_trial

ap = argparse.ArgumentParser()
ap.add_argument("--hand", action="append")
ap.add_argument("--seeds", default="0-9")
ap.add_argument("--sub", action="append", default=[], help="OLD=>NEW, a substring of the task file")
ap.add_argument("--task", default="tasks/towel_picking.prim")
a = ap.parse_args()
text = Path(a.task).read_text()
for s in a.sub:
    old, new = s.split("=>")
    assert old in text, old
    text = text.replace(old, new)
tmp = Path(tempfile.mkdtemp()) / "towel_picking.prim"
tmp.write_text(text)
lo, hi = (int(x) for x in a.seeds.split("-"))
for hand in a.hand or ["fig6_minimal", "yaskawa_4f"]:
    p = plan(tmp, f"hand_profiles/{hand}.toml")
    assert p.problem is None, (p.message, [str(d) for d in p.diagnostics])
    ok = 0
    sim = cpu = 0.0
    worst, fails = 0.0, []
    for seed in range(lo, hi + 1):
        c0 = time.process_time()
        r = run_trial(p, seed)
        cpu += time.process_time() - c0
        sim += r.sim_s
        ok += r.success
        worst = max(worst, r.measures.get("lower_moved_max", 0.0))
        if not r.success:
            fails.append((seed, r.failure, r.state, r.detail))
    n = hi - lo + 1
    print(f"{hand}: {ok}/{n}, sim {sim / n:.2f} s, cpu {cpu / n:.2f} s per trial, lower moved max {worst * 1e3:.2f} mm")
    for f in fails:
        print("   ", *f)
