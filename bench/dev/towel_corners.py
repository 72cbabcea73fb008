"""The compiled towel task at the corners of the scene's randomisation: each case
overrides some `TowelParams` fields (towel_kit.PARAM_OVERRIDES) on a few seeds.

    python bench/dev/towel_corners.py [--hand fig6_minimal] [--seeds 3]
"""
from __future__ import annotations

import argparse
import itertools

from primdsl.sim.run import plan, run_trial
from primdsl.sim.scenes import towel_kit

ap = argparse.ArgumentParser()
ap.add_argument("--hand", action="append")
ap.add_argument("--seeds", type=int, default=2)
ap.add_argument("--seed0", type=int, default=700)
a = ap.parse_args()
stacks = {"3x10mm": (0.010,) * 3, "6x16mm": (0.016,) * 6, "3x16mm": (0.016,) * 3, "6x10mm": (0.010,) * 6}
cases = []
for (sn, th), (dx, dz) in itertools.product(stacks.items(), [(-0.010, 0.005), (0.010, -0.005), (-0.010, -0.005), (0.010, 0.005)]):
    cases.append({"name": f"{sn} dx{dx * 1e3:+.0f} dz{dz * 1e3:+.0f}", "n_towels": len(th), "thicknesses": th, "dx": dx, "dz": dz})
for fl, ks, m in itertools.product((0.045, 0.060), (0.005, 0.1), (0.04, 0.1)):
    cases.append({"name": f"flap{fl * 1e3:.0f} k{ks:g} m{m * 1e3:.0f}g", "flap_length": fl, "hinge_stiffness": ks, "mass": m})
for fr, ff, noise in itertools.product((0.6, 1.0), (0.3, 0.6), (0.015,)):
    cases.append({"name": f"mu{fr} fold{ff} noise{noise}", "friction": fr, "fold_friction": ff, "sensor_noise": noise})
for hand in a.hand or ["fig6_minimal", "yaskawa_4f"]:
    p = plan("tasks/towel_picking.prim", f"hand_profiles/{hand}.toml")
    bad = 0
    for c in cases:
        ov = {k: v for k, v in c.items() if k != "name"}
        towel_kit.PARAM_OVERRIDES.clear()
        towel_kit.PARAM_OVERRIDES.update(ov)
        out = []
        for seed in range(a.seed0, a.seed0 + a.seeds):
            r = run_trial(p, seed)
            out.append("ok" if r.success else f"{r.failure}@{r.state}")
            bad += not r.success
        moved = r.measures.get("lower_moved_max", float("nan")) * 1e3
        print(f"{hand:13s} {c['name']:28s} {' '.join(out)}  (last: lower moved {moved:.2f} mm, sim {r.sim_s:.1f} s)", flush=True)
    towel_kit.PARAM_OVERRIDES.clear()
    print(f"{hand}: {bad} failures in {len(cases) * a.seeds} corner trials")
