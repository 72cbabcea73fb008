"""A finger's reach: fingertip positions sampled over its joint ranges.

`sample_reach(model, data, joints, site, n, rng)` sets the finger's joints to `n` uniform
draws from their ranges (the other joints as they are in `data`; coupled joints as the
draws give them), runs forward kinematics and returns the control point's world
positions (n x 3). `data` is restored afterwards. The backend's palm follow and the
compile-time reachability check use it.
"""
from __future__ import annotations

import mujoco
import numpy as np


def sample_reach(model: mujoco.MjModel, data: mujoco.MjData, joints: list[int], site: int, n: int,
                 rng: np.random.Generator) -> np.ndarray:
    qpos = data.qpos.copy()
    adr = np.array([model.jnt_qposadr[j] for j in joints])
    lo = np.array([model.jnt_range[j, 0] for j in joints])
    hi = np.array([model.jnt_range[j, 1] for j in joints])
    draws = lo + (hi - lo) * rng.random((n, len(joints)))
    out = np.empty((n, 3))
    for k in range(n):
        data.qpos[adr] = draws[k]
        mujoco.mj_kinematics(model, data)
        out[k] = data.site_xpos[site]
    data.qpos[:] = qpos
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    return out
