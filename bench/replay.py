"""The controller's overhead over bare physics, for one episode of a compiled task.

`overhead(p, seed)` runs the episode three times on fresh backends of the same seed:

1. timed: `run_program` on a backend that also times its mj_step calls;
2. recorded: the same episode, recording before every physics step the ctrl vector and,
   whenever the controller switched a mode, the actuator gains (the episode must repeat
   exactly: same ticks, same outcome);
3. replayed: the recorded ctrl and gain switches fed to mj_step with the scene's own
   per-step hooks (the cap's lock and thread mechanism, the towel scene's tracking for
   its verdict) and nothing else: what the physics costs without the controller.

``replay`` = wall of 1 / wall of 3 is the overhead ratio of `bench/run.py`; ``in_run``
divides by the mj_step time measured inside run 1 instead (the timer's own cost inflates
it). ``replay_drift`` is how far the replay's final qpos is from the recorded run's.
"""
from __future__ import annotations

import time
from typing import Any

from primdsl.sim.run import Plan


def backend(p: Plan, seed: int):
    """A fresh MuJoCo backend of the plan's scene and hand, timing its mj_step calls."""
    from primdsl.sim.backend import MujocoBackend
    from primdsl.sim.scenes import kit

    k = kit(p.scene.name)
    return MujocoBackend(k.make_scene(seed), k.make_hand(p.spec), seed, time_physics=True)


def overhead(p: Plan, seed: int) -> dict[str, Any]:
    """Wall of the interpreted episode vs mj_step inside it vs a bare replay of its ctrl."""
    import mujoco
    import numpy as np

    from primdsl.runtime.interpreter import run_program

    be = backend(p, seed)
    r = run_program(p.program, be, wall_limit=120.0)
    rec = backend(p, seed)
    ctrls: list[np.ndarray] = []
    gains: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    rm, rscene = rec.model, rec.scene
    last = [rm.actuator_gainprm.copy(), rm.actuator_biasprm.copy()]
    orig_before = rscene.before_step

    def recording_before(m, d) -> None:
        if not (np.array_equal(m.actuator_gainprm, last[0]) and np.array_equal(m.actuator_biasprm, last[1])):
            last[0], last[1] = m.actuator_gainprm.copy(), m.actuator_biasprm.copy()
            gains[len(ctrls)] = (last[0], last[1])
        ctrls.append(d.ctrl.copy())
        orig_before(m, d)

    rscene.before_step = recording_before  # type: ignore[method-assign]
    r2 = run_program(p.program, rec, wall_limit=120.0)
    assert r2.ticks == r.ticks and r2.failure == r.failure, "the episode is not deterministic"
    end = rec.data.qpos.copy()
    bare = backend(p, seed)
    bare.start()
    m, d, scene = bare.model, bare.data, bare.scene
    before, after, mj_step = scene.before_step, scene.after_step, mujoco.mj_step
    t0 = time.perf_counter()
    for i, c in enumerate(ctrls):
        g = gains.get(i)
        if g is not None:
            m.actuator_gainprm[:] = g[0]
            m.actuator_biasprm[:] = g[1]
        d.ctrl[:] = c
        before(m, d)
        mj_step(m, d)
        after(m, d)
    replay = time.perf_counter() - t0
    return {"seed": seed, "ticks": r.ticks, "success": r.success, "run_wall": r.wall,
            "mj_step_in_run": be.physics_wall, "replay_wall": replay,
            "replay_drift": float(np.max(np.abs(d.qpos - end))),
            "in_run": r.wall / be.physics_wall, "replay": r.wall / replay,
            "tick_us": (r.wall - replay) / r.ticks * 1e6}
