"""The controller's overhead over bare physics, for one episode of a compiled task.

`overhead(p, seed)` records the episode once, then times it `reps` times each way,
interleaved (run, replay, run, replay, ...), each on a fresh backend of the same seed:

* recorded: `run_program` on a backend that records before every physics step the ctrl
  vector; whenever the controller switched a mode or set a ramp's goal, the actuator
  gains and activation ranges; and whenever it placed a target (the rig's position
  actuators hold it in their activation), the activations;
* timed inside: `run_program` on a backend that times its mj_step calls (``in_run``);
* run: `run_program` again (the episode must repeat exactly: same ticks, same outcome);
* replay: the recorded ctrl, switches and placed targets fed to mj_step with the scene's own
  per-step hooks (the cap's lock and thread mechanism, the towel scene's tracking for
  its verdict) and nothing else: what the physics costs without the controller. A scene
  whose hooks run once a control period (``per_step_hooks = False``: the data scenes)
  is replayed as the backend steps it: the ctrl, the hooks and one mj_step call of the
  period's physics steps.

``replay`` = best run wall / best replay wall is the overhead ratio of `bench/run.py`:
the best of a few interleaved repeats, because a shared machine only ever adds time.
``cpu`` is the same ratio of the thread's CPU seconds (`time.thread_time`): on a loaded
machine it leaves out the time other processes hold the core, which wall time does not.
``in_run`` divides a run's wall by the mj_step time measured inside it instead (the
timer's own cost inflates it). ``replay_drift`` is how far the replay's final qpos is
from the recorded run's.
"""
from __future__ import annotations

import time
from typing import Any

from primdsl.sim.run import Plan


def backend(p: Plan, seed: int, time_physics: bool = False):
    """A fresh MuJoCo backend of the plan's scene and hand (optionally timing mj_step):
    the rig's, or an articulated hand's when the plan simulates an MJCF model."""
    from primdsl.sim.backend import MujocoBackend
    from primdsl.sim.scenes import kit

    k = kit(p.scene.name)
    if p.options.get("articulated"):
        from primdsl.sim.articulated.backend import ArticulatedBackend

        joints = {f.name: f.joints for f in p.mapping.profile.fingers}
        return ArticulatedBackend(k.make_scene(seed), k.make_hand(p.spec), p.hand_path, joints, seed,
                                  time_physics=time_physics, tip_sensors=bool(p.options.get("tip_sensors")),
                                  plane=p.program.plane)
    return MujocoBackend(k.make_scene(seed), k.make_hand(p.spec), seed, time_physics=time_physics)


def record(p: Plan, seed: int):
    """Run the episode once, recording the ctrl before every step and the gain switches."""
    import numpy as np

    from primdsl.runtime.interpreter import run_program

    rec = backend(p, seed)
    ctrls: list = []
    gains: dict = {}
    acts: dict = {}
    rm, rscene = rec.model, rec.scene
    last = [rm.actuator_gainprm.copy(), rm.actuator_biasprm.copy(), rm.actuator_actrange.copy(), rec.data.act.copy()]
    orig_before, orig_after = rscene.before_step, rscene.after_step

    def recording_before(m, d) -> None:
        if not (np.array_equal(m.actuator_gainprm, last[0]) and np.array_equal(m.actuator_biasprm, last[1])
                and np.array_equal(m.actuator_actrange, last[2])):
            last[0], last[1], last[2] = m.actuator_gainprm.copy(), m.actuator_biasprm.copy(), m.actuator_actrange.copy()
            gains[len(ctrls)] = (last[0], last[1], last[2])
        if not np.array_equal(d.act, last[3]):  # a target the controller placed
            acts[len(ctrls)] = d.act.copy()
        ctrls.append(d.ctrl.copy())
        orig_before(m, d)

    def recording_after(m, d) -> None:
        orig_after(m, d)
        last[3] = d.act.copy()  # what MuJoCo made of it: a change before the next step is the controller's

    rscene.before_step = recording_before  # type: ignore[method-assign]
    rscene.after_step = recording_after  # type: ignore[method-assign]
    r = run_program(p.program, rec, wall_limit=120.0)
    return r, rec, ctrls, (gains, acts)


def replay(p: Plan, seed: int, ctrls: list, switches: tuple, cpu: list | None = None):
    """mj_step over the recorded ctrl with the scene's hooks: (wall seconds, final qpos);
    the thread's CPU seconds appended to `cpu` if given."""
    import mujoco

    bare = backend(p, seed)
    bare.start()
    m, d, scene = bare.model, bare.data, bare.scene
    before, after, mj_step = scene.before_step, scene.after_step, mujoco.mj_step
    n = 1 if bare._per_step or bare._nsub == 1 else bare._nsub  # physics steps between two hook calls
    c0 = time.thread_time()
    t0 = time.perf_counter()
    gains, acts = switches
    for i, c in enumerate(ctrls):
        g = gains.get(i)
        if g is not None:
            m.actuator_gainprm[:] = g[0]
            m.actuator_biasprm[:] = g[1]
            m.actuator_actrange[:] = g[2]
        a = acts.get(i)
        if a is not None:
            d.act[:] = a
        d.ctrl[:] = c
        before(m, d)
        if n == 1:
            mj_step(m, d)
        else:
            mj_step(m, d, n)
        after(m, d)
    wall = time.perf_counter() - t0
    if cpu is not None:
        cpu.append(time.thread_time() - c0)
    return wall, d.qpos.copy()


def overhead(p: Plan, seed: int, reps: int = 3) -> dict[str, Any]:
    """Best wall of the interpreted episode vs best wall of a bare replay of its ctrl."""
    import numpy as np

    from primdsl.runtime.interpreter import run_program

    rec_r, rec, ctrls, switches = record(p, seed)
    inside = backend(p, seed, time_physics=True)
    timed = run_program(p.program, inside, wall_limit=120.0)
    runs, replays, runs_cpu, replays_cpu = [], [], [], []
    drift = 0.0
    for _ in range(max(1, reps)):
        be = backend(p, seed)
        c0 = time.thread_time()
        r = run_program(p.program, be, wall_limit=120.0)
        runs_cpu.append(time.thread_time() - c0)
        assert r.ticks == rec_r.ticks and r.failure == rec_r.failure, "the episode is not deterministic"
        runs.append(r.wall)
        wall, qpos = replay(p, seed, ctrls, switches, replays_cpu)
        replays.append(wall)
        drift = max(drift, float(np.max(np.abs(qpos - rec.data.qpos))))
    run, rep = min(runs), min(replays)
    return {"seed": seed, "ticks": rec_r.ticks, "success": rec_r.success, "run_wall": run,
            "timed_wall": timed.wall, "mj_step_in_run": inside.physics_wall, "replay_wall": rep, "replay_drift": drift,
            "in_run": timed.wall / inside.physics_wall, "replay": run / rep,
            "tick_us": (run - rep) / rec_r.ticks * 1e6, "runs": runs, "replays": replays,
            "run_cpu": min(runs_cpu), "replay_cpu": min(replays_cpu), "cpu": min(runs_cpu) / min(replays_cpu)}
