"""Where the wall time of one compiled towel episode goes, per control period.

Wraps the backend's protocol methods with timers (which costs about 0.2 us a call, so
the backend share is slightly overstated) and reports, per tick, mj_step, the backend's
own work (step() minus mj_step, command, force, position), the run's on_tick hook and
the interpreter (the rest of run_program).

    python bench/dev/towel_overhead.py [fig6_minimal|yaskawa_4f] [seeds...]
"""
import sys
import time

from primdsl.runtime.interpreter import run_program
from primdsl.sim.backend import MujocoBackend
from primdsl.sim.run import plan
from primdsl.sim.scenes import kit

hand = sys.argv[1] if len(sys.argv) > 1 else "fig6_minimal"
seeds = [int(s) for s in sys.argv[2:]] or [1, 2, 3]
p = plan("tasks/towel_picking.prim", f"hand_profiles/{hand}.toml")
k = kit(p.scene.name)
tot = {"run": 0.0, "physics": 0.0, "backend": 0.0, "ticks": 0, "cpu": 0.0}
calls: dict[str, int] = {}
for seed in seeds:
    be = MujocoBackend(k.make_scene(seed), k.make_hand(p.spec), seed, time_physics=True)
    acc = {"t": 0.0}
    for name in ("step", "force", "position", "command"):
        f = getattr(be, name)

        def timed(*a, _f=f, _n=name):
            t0 = time.perf_counter()
            r = _f(*a)
            acc["t"] += time.perf_counter() - t0
            calls[_n] = calls.get(_n, 0) + 1
            return r
        setattr(be, name, timed)
    c0 = time.process_time()
    r = run_program(p.program, be)
    tot["cpu"] += time.process_time() - c0
    tot["run"] += r.wall
    tot["physics"] += be.physics_wall
    tot["backend"] += acc["t"] - be.physics_wall
    tot["ticks"] += r.ticks
    print(f"seed {seed}: {r.ticks} ticks, run {r.wall:.2f} s (cpu {time.process_time() - c0:.2f}), "
          f"mj_step {be.physics_wall:.2f} s, {'ok' if r.success else r.failure}")
n = tot["ticks"]
interp = tot["run"] - tot["physics"] - tot["backend"]
print(f"{hand}: per tick mj_step {tot['physics'] / n * 1e6:.1f} us, backend {tot['backend'] / n * 1e6:.1f} us, "
      f"interpreter {interp / n * 1e6:.1f} us; run/mj_step {tot['run'] / tot['physics']:.3f}; "
      f"calls per tick " + ", ".join(f"{c} {v / n:.2f}" for c, v in calls.items()))
