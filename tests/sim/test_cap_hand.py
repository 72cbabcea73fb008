"""The cap scene with `cap_hand()` on `MujocoBackend`: grasp, log-roll, lift test, verdict.

The hand is driven through the Backend protocol only (commands, `force()`, `position()`);
the cap's ground truth is read afterwards to judge."""
from __future__ import annotations

import math

import numpy as np
import pytest

from primdsl.backend import AxisCommand
from primdsl.sim.backend import MujocoBackend
from primdsl.sim.scenes.cap import (
    LIFT_SUCCESS,
    CapParams,
    CapScene,
    CapStage,
    cap_hand,
    sample_cap_params,
)

pytestmark = pytest.mark.sim
GRASP = 6.0  # N, F1 along -y
PAD_R = cap_hand().fingers[0].tip_size[0]


def cmd(be, f, ax, mode, **kw):
    be.command(f, ax, AxisCommand(mode, **kw))


def run(be, T):
    for _ in range(int(round(T / be.control_period))):
        be.step()


def ramp(be, moves, T):
    """Position ramps {(finger, axis): (from, to)} over T seconds."""
    n = int(round(T / be.control_period))
    for k in range(1, n + 1):
        for (f, ax), (a, b) in moves.items():
            cmd(be, f, ax, "p", position=a + (b - a) * k / n, velocity=(b - a) / T if k < n else 0.0)
        be.step()


def grasp(be, v=0.03, thresh=0.3):
    """Close F0 (+y) and F1 (-y); stop each on contact; then F1 pushes -GRASP along y."""
    y = {"F0": be.position("F0")[1], "F1": be.position("F1")[1]}
    sign = {"F0": 1.0, "F1": -1.0}
    moving = set(y)
    for _ in range(int(1.0 / be.control_period)):
        for f in moving:
            y[f] += sign[f] * v * be.control_period
            cmd(be, f, "y", "p", position=y[f])
        be.step()
        for f in list(moving):
            if sign[f] * be.force(f)[1] > thresh:
                moving.discard(f)
                cmd(be, f, "y", "p", position=be.position(f)[1])
        if not moving:
            break
    assert not moving, "no contact"
    cmd(be, "F1", "y", "f", force=-GRASP)
    cmd(be, "F0", "y", "p", position=be.position("F0")[1])
    run(be, 0.15)


def lift_dfz(be, eps=0.001):
    """Hold z, raise both fingers by eps, return the rise of the summed z force."""
    for f in ("F0", "F1"):
        cmd(be, f, "z", "p", position=be.position(f)[2])
    run(be, 0.05)
    before = mean_fz(be)
    z = {f: be.position(f)[2] for f in ("F0", "F1")}
    ramp(be, {(f, "z"): (z[f], z[f] + eps) for f in z}, 0.1)
    run(be, 0.05)
    return mean_fz(be) - before


def mean_fz(be, n=30):
    acc = []
    for _ in range(n):
        be.step()
        acc.append(be.force("F0")[2] + be.force("F1")[2])
    return float(np.mean(acc))


def make(params: CapParams | None = None, seed: int = 0):
    scene = CapScene(params if params is not None else sample_cap_params(seed))
    be = MujocoBackend(scene, cap_hand(), seed)
    be.start()
    run(be, 0.05)
    return scene, be


def test_hand_starts_open_either_side_of_the_cap():
    for seed in (0, 5):
        scene, be = make(seed=seed)
        r = scene.params.radius
        c = scene.true_frame() - scene.nominal_frame()
        p0, p1 = np.array(be.position("F0")), np.array(be.position("F1"))
        assert p0[1] < c[1] - r - PAD_R - 0.003 and p1[1] > c[1] + r + PAD_R + 0.003
        assert -0.015 < p0[2] < 0.0 and -0.015 < p1[2] < 0.0  # within the cap's side
        assert np.allclose(be.force("F0"), 0, atol=0.1) and np.allclose(be.force("F1"), 0, atol=0.1)
        names = [f.name for f in be.fingers()]
        assert names[:2] == ["F0", "F1"]
        assert all(f.tip == "capsule" and f.tip_axis == "x" and f.axes == ("x", "y", "z")
                   for f in cap_hand().fingers)


def test_grasp_points_give_the_radius():
    for seed in (1, 2):
        scene, be = make(seed=seed)
        grasp(be)
        r = 0.5 * (be.position("F1")[1] - be.position("F0")[1]) - PAD_R
        assert r == pytest.approx(scene.params.radius, abs=4e-4)
        # the fixed surface carries the grasp: F0 feels nearly what F1 applies
        assert be.force("F0")[1] > 0.8 * GRASP


def test_press_and_quarter_turn_log_roll_passes_the_lugs():
    p = sample_cap_params(4)
    scene, be = make(p, seed=4)
    grasp(be)
    r = 0.5 * (be.position("F1")[1] - be.position("F0")[1]) - PAD_R
    for f in ("F0", "F1"):
        cmd(be, f, "z", "f", force=-3.0)
    run(be, 0.2)
    assert scene.stage is CapStage.UNLOCKED
    x0, x1 = be.position("F0")[0], be.position("F1")[0]
    d = r * math.pi / 2
    ramp(be, {("F0", "x"): (x0, x0 + d), ("F1", "x"): (x1, x1 - d)}, d / 0.04)
    assert scene.stage is CapStage.THREADED
    assert scene.cap_angle(be.data) == pytest.approx(math.pi / 2, rel=0.1)  # rolled, not slid


def test_turning_without_the_press_does_not_turn_a_locked_cap():
    scene, be = make(seed=6)
    grasp(be)
    x0, x1 = be.position("F0")[0], be.position("F1")[0]
    ramp(be, {("F0", "x"): (x0, x0 + 0.02), ("F1", "x"): (x1, x1 - 0.02)}, 0.5)
    assert scene.stage is CapStage.LOCKED
    assert abs(scene.cap_angle(be.data)) < 0.02


@pytest.mark.parametrize("seed", (0, 9))
def test_lift_test_force_separates_threaded_from_free(seed):
    out = {}
    for stage in (CapStage.THREADED, CapStage.FREE):
        scene, be = make(seed=seed)
        scene.set_stage(be.model, be.data, stage)
        grasp(be)
        out[stage] = lift_dfz(be)
        assert scene.stage is stage
    assert out[CapStage.THREADED] > 2.0, out
    assert out[CapStage.FREE] < 0.3, out


def test_verdict_success_then_dropped():
    scene, be = make(seed=3)
    scene.set_stage(be.model, be.data, CapStage.FREE)
    grasp(be)
    z = {f: be.position(f)[2] for f in ("F0", "F1")}
    ramp(be, {(f, "z"): (z[f], z[f] + 0.03) for f in z}, 0.6)
    run(be, 0.1)
    v = be.verdict()
    assert v.success, v
    assert scene.cap_height(be.data) >= LIFT_SUCCESS
    # open the fingers: the cap falls back onto the bottle
    y = {f: be.position(f)[1] for f in ("F0", "F1")}
    ramp(be, {("F0", "y"): (y["F0"], y["F0"] - 0.01), ("F1", "y"): (y["F1"], y["F1"] + 0.01)}, 0.2)
    run(be, 0.6)
    v = be.verdict()
    assert not v.success and v.failure == "dropped", v
    assert scene.cap_height(be.data) < 0.005


def test_verdict_still_threaded_when_a_threaded_cap_is_pulled():
    scene, be = make(seed=2)
    scene.set_stage(be.model, be.data, CapStage.THREADED)
    grasp(be)
    z = {f: be.position(f)[2] for f in ("F0", "F1")}
    ramp(be, {(f, "z"): (z[f], z[f] + 0.03) for f in z}, 0.6)
    v = be.verdict()
    assert not v.success and v.failure == "still_threaded", v
    assert scene.cap_height(be.data) < 0.001
