"""Physics options of the towel scene against the compiled episode: CPU seconds per trial
(process time, less sensitive to other load than wall time) and success.

    python bench/dev/towel_options.py --hand fig6_minimal --seeds 0-5 \
        --opt tolerance=1e-6 --opt jacobian=dense --opt sleep=1
"""
from __future__ import annotations

import argparse
import time

import mujoco

from primdsl.sim import run as R
from primdsl.sim.scenes import towel

ap = argparse.ArgumentParser()
ap.add_argument("--hand", default="fig6_minimal")
ap.add_argument("--seeds", default="0-5")
ap.add_argument("--opt", action="append", default=[])
a = ap.parse_args()
lo, hi = (int(x) for x in a.seeds.split("-"))
opts = dict(kv.split("=") for kv in a.opt)
orig = towel.TowelScene.build


def build(self, spec):
    orig(self, spec)
    o = spec.option
    for k, v in opts.items():
        if k == "jacobian":
            o.jacobian = {"dense": mujoco.mjtJacobian.mjJAC_DENSE, "sparse": mujoco.mjtJacobian.mjJAC_SPARSE,
                          "auto": mujoco.mjtJacobian.mjJAC_AUTO}[v]
        elif k == "cone":
            o.cone = {"elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC, "pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL}[v]
        elif k == "solver":
            o.solver = {"newton": mujoco.mjtSolver.mjSOL_NEWTON, "cg": mujoco.mjtSolver.mjSOL_CG,
                        "pgs": mujoco.mjtSolver.mjSOL_PGS}[v]
        elif k == "sleep":
            if int(v):
                o.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
        elif k == "island":
            if not int(v):
                o.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_ISLAND)
        elif k in ("iterations", "ls_iterations"):
            setattr(o, k, int(v))
        else:
            setattr(o, k, float(v))


towel.TowelScene.build = build
p = R.plan("tasks/towel_picking.prim", f"hand_profiles/{a.hand}.toml")
cpu = ok = steps = 0
phys = 0.0
for seed in range(lo, hi + 1):
    c0 = time.process_time()
    r = R.run_trial(p, seed)
    dc = time.process_time() - c0
    cpu += dc
    phys += r.physics_s
    ok += r.success
    steps += r.sim_s
    print(f"  seed {seed}: {'ok' if r.success else r.failure} cpu {dc:.2f} s sim {r.sim_s:.2f} s "
          f"lower {r.measures.get('lower_moved_max', float('nan')) * 1e3:.2f} mm", flush=True)
n = hi - lo + 1
print(f"{a.hand} {opts}: {ok}/{n}, cpu {cpu / n:.2f} s/trial, mj_step wall {phys / steps * 1e3:.1f} us per sim ms")
