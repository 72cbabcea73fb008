"""Search strokes of the compiled towel task: the gap detector against ground truth, and the
longest stretch of the stroke without contact before the stack's top (what `end_distance`
must exceed). Optionally saves the strokes as test fixtures.

    python bench/dev/towel_strokes.py --hand fig6_minimal --seeds 0-19 [--save DIR]
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from primdsl.patterns import detect_gaps
from primdsl.runtime.interpreter import run_program
from primdsl.sim.backend import MujocoBackend
from primdsl.sim.run import plan
from primdsl.sim.scenes import kit


def stroke(p, seed: int, stop_after_search: bool = True):
    k = kit(p.scene.name)
    scene = k.make_scene(seed)
    be = MujocoBackend(scene, k.make_hand(p.spec), seed)
    truth = scene.truth()
    stop = {"C->D.1"} if stop_after_search else set()

    class Done(Exception):
        pass

    def tick(it):
        if it.cur.name in stop:
            raise Done

    try:
        r = run_program(p.program, be, on_tick=tick, max_time=60)
        log = r.search.get("Search3")
    except Done:
        log = None
    return scene, truth, log, be


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--hand", default="fig6_minimal")
    ap.add_argument("--seeds", default="0-9")
    ap.add_argument("--save", type=Path)
    ap.add_argument("--end-force", type=float, default=0.06)
    a = ap.parse_args()
    lo, hi = (int(x) for x in a.seeds.split("-"))
    p = plan("tasks/towel_picking.prim", f"hand_profiles/{a.hand}.toml")
    act = next(x for st in p.program.states for x in st.activities if x.kind == "search")
    kw = {k: act.params[k] for k in ("smooth", "prominence", "merge", "min_rise", "climb") if act.params.get(k)}
    # the interpreter's search log is kept on the Interpreter: run again and grab it
    from primdsl.runtime import interpreter as I

    for seed in range(lo, hi + 1):
        grabbed = {}
        orig = I._Search.finish

        def finish(self, _orig=orig):
            _orig(self)
            grabbed["z"], grabbed["f"] = list(self.stroke), list(self.force)

        I._Search.finish = finish
        try:
            scene, truth, _, be = stroke(p, seed, stop_after_search=True)
        finally:
            I._Search.finish = orig
        if not grabbed:
            print(f"seed {seed}: no stroke")
            continue
        z, f = np.array(grabbed["z"]), np.array(grabbed["f"])
        res = detect_gaps(z, f, **kw)
        top = truth["top_z"]
        seen = np.argmax(f > 2 * a.end_force)
        low = f < a.end_force
        span, best, start = 0.0, 0.0, None
        for i in range(seen, len(z)):
            if z[i] > top:
                break
            if low[i]:
                start = z[i] if start is None else start
                best = max(best, z[i] - start)
            elif f[i] > 2 * a.end_force:
                start = None
        err = (res.top_gap - truth["top_gap_z"]) * 1e3 if res.top_gap is not None else float("nan")
        print(f"seed {seed}: n={scene.params.n_towels} H={np.mean(scene.params.thicknesses) * 1e3:.1f} mm "
              f"stroke {z[0] * 1e3:+.1f}..{z[-1] * 1e3:+.1f} mm top {top * 1e3:+.1f} gaps found "
              f"{[round(g * 1e3, 1) for g in res.gaps]} true {[round(g * 1e3, 1) for g in truth['gaps_z']]} "
              f"err {err:+.2f} mm; longest no-contact stretch below the top {best * 1e3:.1f} mm", flush=True)
        if a.save:
            a.save.mkdir(parents=True, exist_ok=True)
            doc = {"hand": a.hand, "seed": seed, "source": "tasks/towel_picking.prim, state C (Search3)",
                   "params": kw, "true_top_gap_z": truth["top_gap_z"], "true_gaps_z": truth["gaps_z"],
                   "top_z": top, "z_um": [int(round(v * 1e6)) for v in z], "fx_mN": [int(round(v * 1e3)) for v in f]}
            (a.save / f"stroke_task_{a.hand}_{seed}.json").write_text(json.dumps(doc))


if __name__ == "__main__":
    main()
