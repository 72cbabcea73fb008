"""Run the compiled towel task on one seed and print every state entry with the physics.

Ground truth is printed for development only (the program never sees it).

    python bench/dev/towel_debug.py --hand fig6_minimal --seed 0 [--task F]
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from primdsl.runtime.interpreter import run_program
from primdsl.sim.backend import MujocoBackend
from primdsl.sim.run import plan
from primdsl.sim.scenes import kit

HANDS = {"fig6_minimal": "hand_profiles/fig6_minimal.toml", "yaskawa_4f": "hand_profiles/yaskawa_4f.toml"}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--hand", default="fig6_minimal")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--task", default="tasks/towel_picking.prim")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    p = plan(a.task, HANDS.get(a.hand, a.hand))
    assert p.problem is None, p.message
    k = kit(p.scene.name)
    scene = k.make_scene(a.seed)
    hand = k.make_hand(p.spec)
    be = MujocoBackend(scene, hand, a.seed, time_physics=True)
    print("params", scene.params)
    print("truth", {kk: np.round(v, 4) for kk, v in scene.truth().items()})
    last = [None]
    w0 = time.perf_counter()

    def tick(it):
        name = it.cur.name
        if name != last[0] and not a.quiet:
            last[0] = name
            fs = "  ".join(f"{f}={np.round(be.position(f), 4)} F={np.round(be.force(f), 2)}" for f in p.program.fingers)
            print(f"t={it.t:7.3f} w={time.perf_counter() - w0:5.2f} {name:14s} {fs} lower={scene.lower_moved_max * 1e3:.2f}mm "
                  f"rise={scene.top_rise(be.data) * 1e3:.1f}mm")
    r = run_program(p.program, be, on_tick=tick, max_time=120)
    for _ in range(200):
        be.step()
    v = scene.verdict(be.model, be.data)
    print(f"result success={r.success} failure={r.failure} state={r.state} {r.message}")
    print("values", {kk: round(vv, 4) for kk, vv in r.values.items()}, "results", r.results)
    print(f"verdict {v.success} {v.failure} {v.detail}  sim={r.time:.2f}s wall={r.wall:.2f}s physics={be.physics_wall:.2f}s "
          f"ratio={r.wall / be.physics_wall:.3f}")


if __name__ == "__main__":
    main()
