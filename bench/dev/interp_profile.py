"""Per-tick cost of the interpreter's parts on the compiled towel episode, in situ
(wrapped with perf_counter_ns timers, about 0.1-0.2 us a call of their own).

    python bench/dev/interp_profile.py [fig6_minimal|yaskawa_4f] [seeds...]
"""
import sys
import time

from primdsl.runtime import interpreter as I
from primdsl.sim.backend import MujocoBackend
from primdsl.sim.run import plan
from primdsl.sim.scenes import kit

hand = sys.argv[1] if len(sys.argv) > 1 else "fig6_minimal"
seeds = [int(s) for s in sys.argv[2:]] or [1, 2]
p = plan("tasks/towel_picking.prim", f"hand_profiles/{hand}.toml")
k = kit(p.scene.name)
pc = time.perf_counter_ns
acc: dict[str, int] = {}


def wrap(cls, name, key=None):
    f = getattr(cls, name)

    def timed(*a, **kw):
        t = pc()
        try:
            return f(*a, **kw)
        finally:
            acc[key or name] = acc.get(key or name, 0) + pc() - t
    setattr(cls, name, timed)


wrap(I.Interpreter, "_command_all")
wrap(I.Interpreter, "_decide")
wrap(I._Search, "tick", "search.tick")
wrap(I._Insert, "tick", "insert.tick")
ticks = 0
wall = phys = 0.0
be_t = {"step": 0, "command": 0, "force": 0, "position": 0, "time": 0}
for seed in seeds:
    be = MujocoBackend(k.make_scene(seed), k.make_hand(p.spec), seed, time_physics=True)
    for name in be_t:
        f = getattr(be, name)

        def timed(*a, _f=f, _n=name):
            t = pc()
            r = _f(*a)
            be_t[_n] += pc() - t
            return r
        setattr(be, name, timed)
    r = I.run_program(p.program, be)
    ticks += r.ticks
    wall += r.wall
    phys += be.physics_wall
n = ticks
print(f"{hand}, {len(seeds)} episodes, {n} ticks: run {wall / n * 1e6:.1f} us/tick, mj_step {phys / n * 1e6:.1f} us")
print("  backend (us/tick):", {k_: round((v / 1e3 - (phys * 1e6 if k_ == "step" else 0)) / n, 2) for k_, v in be_t.items()})
print("  interpreter (us/tick, backend calls inside included):", {k_: round(v / 1e3 / n, 2) for k_, v in acc.items()})
