"""Fault injection (`primdsl.sim.faults`): profiles, per-seed draws, the scene and hand
adapters, the faulty backend's sensor faults and fingertip slip, and cap trials under the
default profile. Built on the cap scene (physics only where a test needs it)."""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from primdsl.sim import faults as F
from primdsl.sim.backend import MujocoBackend
from primdsl.sim.run import plan
from primdsl.sim.sweep import run_trials
from primdsl.sim.scenes import cap_kit, towel_kit
from primdsl.sim.scenes.cap import CapParams, CapScene, cap_hand, sample_cap_params

pytestmark = pytest.mark.sim
ROOT = Path(__file__).resolve().parents[2]


def only(**kw) -> F.FaultProfile:
    return F.FaultProfile("test", **kw).check()


def test_shipped_profiles():
    ps = F.load_profiles()
    assert {"none", "default", "sensors", "pose", "friction", "slip", "harsh"} <= set(ps)
    assert not ps["none"].active and F.get_profile("none") is None and F.get_profile(None) is None
    d = F.get_profile("default")
    assert d is not None and d.sensors and d.slip_rate > 0 and any(d.pose_error)
    assert d.friction_scale[0] < 1 < d.friction_scale[1]
    assert ps["harsh"].sensor_noise == 3 * d.sensor_noise  # harsh starts from default
    with pytest.raises(F.FaultError, match="known: none, default"):
        F.get_profile("gentle")


def test_bad_profiles_are_refused(tmp_path):
    bad = tmp_path / "f.toml"
    for body, match in (('[profiles.a]\ndropout = 1.5\n', "dropout"),
                        ('[profiles.a]\nfriction_scale = [1.2, 0.8]\n', "friction_scale"),
                        ('[profiles.a]\nnoise = 1\n', "unknown keys"),
                        ('[profiles.a]\nbase = "a"\n', "its own base"),
                        ('x = 1\n', "no \\[profiles")):
        bad.write_text(body, encoding="utf-8")
        with pytest.raises(F.FaultError, match=match):
            F.load_profiles(bad)


def test_draws_are_a_function_of_the_seed():
    d = F.get_profile("default")
    a, b, c = F.draw(d, 5), F.draw(d, 5), F.draw(d, 6)
    assert (a.pose, a.friction, a.bias) == (b.pose, b.friction, b.bias)
    assert a.pose != c.pose
    for k in range(3):
        assert abs(a.pose[k]) <= d.pose_error[k]
    assert all(abs(v) <= d.sensor_bias for row in a.bias for v in row)
    assert d.friction_scale[0] <= a.friction <= d.friction_scale[1]
    # one kind of fault changed, the draws of the others stay
    e = F.draw(dataclasses.replace(d, slip_rate=5.0, sensor_noise=0.2), 5)
    assert (e.pose, e.friction, e.tip_friction, e.bias) == (a.pose, a.friction, a.tip_friction, a.bias)


def test_scene_and_hand_adapters():
    prof = only(pose_error=(0.002, 0.002, 0.001), friction_scale=(0.5, 0.5), tip_friction_scale=(2.0, 2.0))
    d = F.draw(prof, 3)
    cap = cap_kit.make_scene(3)
    p0 = cap.params
    F.apply_scene("childproof_bottle", cap, d)
    assert cap.params.offset == pytest.approx(tuple(a + b for a, b in zip(p0.offset, d.pose)))
    assert cap.params.friction == pytest.approx(0.5 * p0.friction)
    towel = towel_kit.make_scene(3)
    t0 = towel.params
    F.apply_scene("towel_stack", towel, d)
    assert (towel.params.dx, towel.params.dz) == pytest.approx((t0.dx + d.pose[0], t0.dz + d.pose[2]))
    assert towel.params.friction == pytest.approx(0.5 * t0.friction)
    hand = F.apply_hand(cap_hand(friction=0.8), d)
    assert [f.friction for f in hand.fingers] == pytest.approx([1.6, 1.6])


def _backend(seed: int = 0) -> MujocoBackend:
    be = MujocoBackend(CapScene(CapParams(force_noise=0.01)), cap_hand(), seed)
    be.start()
    return be


def test_bias_and_noise_on_top_of_the_readings():
    be = _backend()
    fb = F.FaultyBackend(be, F.draw(only(sensor_bias=0.05), 1))
    fb.start()
    for _ in range(5):
        fb.step()
        for f in ("F0", "F1"):
            diff = np.subtract(fb.force(f), be.force(f))
            assert diff == pytest.approx(fb.draw.finger_bias[f], abs=1e-12)
    be = _backend()
    fb = F.FaultyBackend(be, F.draw(only(sensor_noise=0.05), 1))
    fb.start()
    diffs = []
    for _ in range(400):
        fb.step()
        diffs.append(np.subtract(fb.force("F1"), be.force("F1")))
    assert np.std(diffs) == pytest.approx(0.05, rel=0.15) and abs(np.mean(diffs)) < 0.01


def test_dropped_samples_repeat_the_previous_reading():
    be = _backend()
    fb = F.FaultyBackend(be, F.draw(only(dropout=0.5), 2))
    fb.start()
    prev, repeats, n = fb.force("F0"), 0, 300
    for _ in range(n):
        fb.step()
        cur = fb.force("F0")
        if cur == prev:
            repeats += 1
        else:
            assert cur == be.force("F0")  # a fresh sample is this tick's reading
        prev = cur
    assert 0.4 * n < repeats < 0.6 * n
    assert fb.draw.counts["dropped"] >= repeats


def test_slip_lowers_one_fingertips_friction_for_a_while():
    be = _backend()
    fb = F.FaultyBackend(be, F.draw(only(slip_rate=40.0, slip_duration=0.01, slip_friction=0.25), 4))
    m = be.model
    g0, g1 = m.geom("tip_F0").id, m.geom("tip_F1").id
    cap_mu = float(m.geom_friction[m.geom("cap_geom").id, 0])
    own = float(m.geom_friction[g0, 0]), int(m.geom_priority[g0])
    seen = set()
    fb.start()
    for _ in range(300):
        fb.step()
        for g in (g0, g1):
            if int(m.geom_priority[g]) > 2:  # during an event: above the cap's priority
                assert m.geom_friction[g, 0] == pytest.approx(0.25 * cap_mu)
                seen.add(g)
    assert seen == {g0, g1} and fb.draw.counts["slips"] >= 4
    while fb._slip["F0"][1] >= 0:
        fb.step()
    assert (float(m.geom_friction[g0, 0]), int(m.geom_priority[g0])) == own  # restored


def test_cap_trials_under_the_default_faults():
    p = plan(ROOT / "tasks" / "childproof_cap.prim", ROOT / "hand_profiles" / "utah_mit.toml")
    seed = min(range(40), key=lambda s: sample_cap_params(s).turns_to_free)
    s = run_trials(p, seed, 1, faults=F.get_profile("default"))
    r = s.results[0]
    assert r.success, (r.failure, r.state, r.detail)
    assert r.faults["profile"] == "default" and r.faults["dropped"] > 0
    assert set(r.faults["bias"]) == {"F0", "F1"}
    assert s.to_dict()["faults"] == "default" and r.to_dict()["faults"]["applied"]["offset"]
    assert not s.unclassified()
    assert math.isfinite(r.sim_s)
