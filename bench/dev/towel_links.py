"""The compiled towel task on an MJCF hand's own bodies, one or more seeds: per program state
the lowest point of every finger link (task frame, mm) and the hand's contacts with anything
outside it (body, geom, force, where), every N ticks.

Ground truth is printed for development only (the program never sees it).

    python bench/dev/towel_links.py --seed 11 [--seed 19 ...] [--task F] [--every 50] [--contacts]
"""
from __future__ import annotations

import argparse

import mujoco
import numpy as np

from primdsl.runtime.interpreter import run_program
from primdsl.sim.articulated.backend import ArticulatedBackend
from primdsl.sim.run import plan

ALLEGRO = "hand_profiles/models/wonik_allegro/right_hand.xml"


def lowest(m: mujoco.MjModel, d: mujoco.MjData, g: int) -> float:
    """World z of geom g's lowest point (box, capsule; else its centre minus its first size)."""
    r = d.geom_xmat[g].reshape(3, 3)
    s = m.geom_size[g]
    z = float(d.geom_xpos[g][2])
    if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
        return z - float(np.abs(r[2]) @ s)
    if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE:
        return z - abs(float(r[2, 2])) * float(s[1]) - float(s[0])
    return z - float(s[0])


def trial(p, seed: int, every: int, contacts: bool, max_time: float) -> None:
    k = p.scene.kit()
    scene = k.make_scene(seed)
    joints = {f.name: f.joints for f in p.mapping.profile.fingers}
    be = ArticulatedBackend(scene, k.make_hand(p.spec), p.hand_path, joints, seed,
                            tip_sensors=True, plane=p.program.plane)
    m, d = be.model, be.data
    origin = scene.nominal_frame()
    geoms = [g for g in range(m.ngeom) if be._hand_geoms[g] and m.geom_contype[g]]
    low: dict[str, dict[str, float]] = {}
    state = [None, 0]
    f6 = np.zeros(6)

    def tick(it):
        name = it.cur.name
        rec = low.setdefault(name, {})
        for g in geoms:
            b = m.body(int(m.geom_bodyid[g])).name.removeprefix("hand/")
            z = lowest(m, d, g) - origin[2]
            rec[b] = min(rec.get(b, z), z)
        for f in p.program.fingers:
            rec[f"<{f} centre>"] = min(rec.get(f"<{f} centre>", 9.0), be.position(f)[2])
        state[1] += 1
        if contacts and (name != state[0] or state[1] % every == 0):
            state[0] = name
            print(f"  t={it.t:6.3f} {name:12s} follow={np.round(np.array(be.follow) * 1e3, 1)} "
                  f"lower moved {scene.lower_moved_max * 1e3:.1f} mm, top shift {scene.top_shift(d) * 1e3:.1f} mm")
            for i in range(d.ncon):
                c = d.contact[i]
                g1, g2 = int(c.geom[0]), int(c.geom[1])
                if be._hand_geoms[g1] == be._hand_geoms[g2]:
                    continue
                g, o = (g1, g2) if be._hand_geoms[g1] else (g2, g1)
                mujoco.mj_contactForce(m, d, i, f6)
                if f6[0] > 0.05:
                    print(f"     {m.body(int(m.geom_bodyid[g])).name}/{m.geom(g).name} on {m.geom(o).name} "
                          f"{f6[0]:.2f} N at {np.round((c.pos - origin) * 1e3, 1)} mm")

    r = run_program(p.program, be, on_tick=tick, max_time=max_time)
    t = scene.truth()
    print(f"seed {seed}: top {t['top_z'] * 1e3:.1f} mm, back edge {t['back_x'] * 1e3:.1f} mm, top gap "
          f"{t['top_gap_z'] * 1e3:.1f} mm; program {'goal' if r.success else r.failure} in {r.state}; "
          f"first unseen contact {be.first_unseen}; sensed {({n: round(v * 1e3, 1) for n, v in r.values.items()})} mm")
    for name, rec in low.items():
        items = " ".join(f"{b}={z * 1e3:.1f}" for b, z in sorted(rec.items()) if z < 0.03)
        print(f"  lowest in {name:12s} {items}")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seed", type=int, action="append", default=None)
    ap.add_argument("--task", default="tasks/towel_picking.prim")
    ap.add_argument("--hand", default=ALLEGRO)
    ap.add_argument("--every", type=int, default=50, help="ticks between two contact listings")
    ap.add_argument("--contacts", action="store_true", help="list the hand's contacts too")
    ap.add_argument("--max-time", type=float, default=40.0)
    a = ap.parse_args(argv)
    p = plan(a.task, a.hand, tip_sensors=True)
    assert p.problem is None, p.message
    for seed in a.seed or [0]:
        trial(p, seed, a.every, a.contacts, a.max_time)


if __name__ == "__main__":
    main()
