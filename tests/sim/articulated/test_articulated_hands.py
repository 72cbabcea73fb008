"""Articulated hands: the shipped MJCF models' own bodies under task-space hybrid control.

Per shipped hand: a press that holds its force, a grasp that holds while the palm lifts,
and one short trial of each task; `primdsl hand list`; the run's `simulated_hand`."""
from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
import pytest

from conftest import ROOT, TASKS
from primdsl.backend import HAND, AxisCommand
from primdsl.hands import import_mjcf
from primdsl.sim.articulated.backend import ArticulatedBackend
from primdsl.sim.scene import SimFinger, SimHand, Verdict
from primdsl.sim.scenes.probe import ProbeScene

pytestmark = pytest.mark.sim

MODELS = ROOT / "hand_profiles" / "models"
HANDS = {"allegro": MODELS / "wonik_allegro" / "right_hand.xml", "shadow": MODELS / "shadow_hand" / "right_hand.xml"}


def joints(path):
    return {f.name: f.joints for f in import_mjcf(path).fingers}


def backend(scene, fingers, path, cp=0.001):
    return ArticulatedBackend(scene, SimHand("h", fingers), path, joints(path), 0, control_period=cp,
                              tip_sensors=True, time_physics=True)


@pytest.mark.parametrize("name", sorted(HANDS))
def test_a_press_holds_its_force(name):
    path = HANDS[name]
    scene = ProbeScene(palm=(0.0, 0.0, 0.10), wall_x=0.3, table_z=0.02)
    be = backend(scene, (SimFinger("f1", "ff", ("x", "y", "z"), (0.03, 0.0, -0.06)),
                         SimFinger("f2", "mf", ("x", "y", "z"), (-0.03, 0.0, -0.06))), path)
    be.start()
    # round end caps: a log-roll moves them on their arc (FingerInfo.tip_flat empty)
    assert [(i.tip_flat, i.tip_radius > 0.005) for i in be.fingers() if i.name in ("f1", "f2")] == [((), True)] * 2
    x0, y0, z0 = be.position("f1")
    be.command("f1", "z", AxisCommand("p", position=z0, velocity=-0.02, goal=0.025))
    for _ in range(1500):
        be.step()
        if be.force("f1")[2] < -0.2:
            break
    assert be.force("f1")[2] < -0.2, "the fingertip never touched the table"
    be.command("f1", "z", AxisCommand("f", force=-2.5))
    sensed = []
    for _ in range(300):
        be.step()
        sensed.append(be.force("f1")[2])
    after = np.array(sensed[30:])  # after 30 ms
    assert abs(after.mean() + 2.5) < 0.05 * 2.5
    assert np.abs(after + 2.5).max() < 0.15 * 2.5
    assert abs(sensed[-1] + 2.5) < 0.03 * 2.5
    x, y, _ = be.position("f1")
    assert abs(x - x0) < 0.003 and abs(y - y0) < 0.008  # the p axes held while pressing
    assert be.physics_wall > 0


@dataclass
class BoxScene:
    """A 30 mm, 50 g box on a table; task origin at the box's top centre."""

    timestep: float = 0.001
    sensor_noise: float = 0.0
    name: str = "box"

    def build(self, spec):
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.impratio = 10.0
        w = spec.worldbody
        w.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.2, 0.2, 0.02], pos=[0, 0, 0.1 - 0.03 - 0.02])
        box = w.add_body(name="box", pos=[0, 0, 0.1 - 0.015])
        box.add_freejoint()
        box.add_geom(name="box", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.015] * 3, mass=0.05,
                     friction=[1.0, 0.005, 0.0001])

    def nominal_frame(self):
        return np.array([0.0, 0.0, 0.1])

    def palm_home(self):
        return (0.0, 0.0, 0.06)

    def bind(self, model, data):
        self.body = model.body("box").id

    def before_step(self, model, data):
        pass

    def after_step(self, model, data):
        pass

    def verdict(self, model, data):
        return Verdict(True)


@pytest.mark.parametrize("name", sorted(HANDS))
def test_a_grasp_holds_while_lifting(name):
    path = HANDS[name]
    scene = BoxScene()
    be = backend(scene, (SimFinger("F0", "ff", ("x", "y", "z"), (0.0, -0.03, -0.072)),
                         SimFinger("F1", "mf", ("x", "y", "z"), (0.0, 0.03, -0.072))), path)
    be.start()
    z_box = float(be.data.xpos[scene.body][2])
    be.command("F0", "y", AxisCommand("f", force=3.0))
    be.command("F1", "y", AxisCommand("f", force=-3.0))
    for _ in range(400):
        be.step()
    assert be.force("F0")[1] > 2.0 and be.force("F1")[1] < -2.0, "the grasp did not close"
    hz = be.position(HAND)[2]
    be.command(HAND, "z", AxisCommand("p", position=hz, velocity=0.05, goal=hz + 0.03))
    for f in ("F0", "F1"):  # the fingers ride on the palm (as the interpreter sends them)
        z = be.position(f)[2]
        be.command(f, "z", AxisCommand("p", position=z, velocity=0.05, goal=z + 0.03))
    for _ in range(900):
        be.step()
    rise = float(be.data.xpos[scene.body][2]) - z_box
    # held: lifted, not dropped (the Allegro's capsules slip ~2 mm in 30; the Shadow's
    # mesh pads creep ~12 mm, see docs/articulated.md)
    assert rise > {"allegro": 0.025, "shadow": 0.015}[name], f"the box rose {rise * 1e3:.1f} mm"
    for _ in range(300):  # and stays up
        be.step()
    assert float(be.data.xpos[scene.body][2]) - z_box > rise - 0.002
    assert be.force("F0")[1] > 2.0 and be.force("F1")[1] < -2.0, "the grasp did not hold"


def _plan(task, hand, **kw):
    from primdsl.sim.run import plan

    return plan(TASKS / task, hand, **kw)


def test_no_force_sensing_is_refused_and_tip_sensors_are_reported():
    p = _plan("childproof_cap.prim", HANDS["allegro"])
    assert p.problem == "infeasible" and any("force sensor" in u for u in p.mapping.unmet)
    p = _plan("childproof_cap.prim", HANDS["allegro"], tip_sensors=True)
    assert p.problem is None
    sim = p.simulated
    assert sim["kind"] == "articulated" and sim["model"].endswith("right_hand.xml") and sim["joints"] == 16
    assert sim["added_sensors"] == ["tip force sensor on ff", "tip force sensor on mf"]
    rig = _plan("childproof_cap.prim", HANDS["allegro"], tip_sensors=True, rig=True)
    assert rig.problem is None and rig.simulated["kind"] == "rig"


@pytest.mark.parametrize("task,hand,limit,reached", [
    ("childproof_cap.prim", "allegro", 1.1, "press_turn"),
    ("childproof_cap.prim", "shadow", 1.1, "press_turn"),
    ("towel_picking.prim", "allegro", 1.7, "B"),
])
def test_one_short_trial_of_each_task(task, hand, limit, reached):
    from primdsl.sim.run import run_trial
    from primdsl.sim.sweep import run_trials

    p = _plan(task, HANDS[hand], tip_sensors=True)
    r = run_trial(p, 0, max_time=limit)
    assert r.failure == "time_limit", r.detail  # ran until the limit: nothing broke
    assert reached in r.entered, r.entered
    assert isinstance(r.unseen, list)
    s = run_trials(p, 0, 1, max_time=0.05)
    d = s.to_dict()
    assert d["simulated_hand"]["kind"] == "articulated"


def test_hand_list_shows_the_shipped_models(cli):
    code, out, _ = cli("hand", "list")
    assert code == 0
    assert "hand_profiles/models/wonik_allegro/right_hand.xml" in out and "BSD-2-Clause" in out
    assert "hand_profiles/models/shadow_hand/right_hand.xml" in out and "Apache-2.0" in out
    assert "allegro_v4" in out
    import json

    code, out, _ = cli("hand", "list", "--format", "json")
    models = {m["model"]: m for m in json.loads(out)["models"]}
    assert models["allegro_right"]["joints"] == 16 and models["right_shadow_hand"]["joints"] == 24
    for m in models.values():
        assert (ROOT / m["path"]).exists() and (ROOT / m["path"]).with_name("LICENSE").exists()


def test_compile_reports_what_an_mjcf_hand_cannot_reach(cli):
    apart = ROOT / "tests" / "data" / "reach_apart.prim"
    code, _, err = cli("compile", str(apart), "--hand", str(HANDS["allegro"]), "--tip-sensors")
    assert code == 0  # a warning: the dry run's moves, not the physics
    assert "warning[H004]" in err and "'spread.apart'" in err and "along y" in err
    missing = int(err.split("along y: ", 1)[1].split(" mm", 1)[0])
    assert 100 <= missing <= 300  # 300 mm apart, a hand spans a few centimetres
    code, _, err = cli("compile", str(TASKS / "childproof_cap.prim"), "--hand", str(HANDS["allegro"]), "--tip-sensors")
    assert code == 0 and "H004" not in err
    code, _, err = cli("compile", str(TASKS / "childproof_cap.prim"), "--hand", str(HANDS["allegro"]))
    assert code == 1 and "error[H002]" in err and "force sensor" in err


def test_unseen_contacts_and_unreachable_targets_are_failure_causes():
    path = HANDS["allegro"]
    scene = ProbeScene(palm=(0.0, 0.0, 0.10), wall_x=0.3, table_z=0.02)
    fingers = (SimFinger("f1", "ff", ("x", "y", "z"), (0.03, 0.0, -0.06)),
               SimFinger("f2", "mf", ("x", "y", "z"), (-0.03, 0.0, -0.06)))
    be = backend(scene, fingers, path)
    be.start()
    assert be.failure_cause() is None
    x1, x2 = be.position("f1")[0], be.position("f2")[0]
    be.command("f1", "x", AxisCommand("p", position=x1 + 0.10))  # 260 mm apart: no palm position fits
    be.command("f2", "x", AxisCommand("p", position=x2 - 0.10))
    for _ in range(50):
        be.step()
    cls, words = be.failure_cause()
    assert cls == "out_of_reach" and "along x" in words
    be = backend(scene, fingers, path)
    be.start()
    hz = be.position(HAND)[2]  # the palm down onto the table: links touch it, the tips are not sensed there
    be.command(HAND, "z", AxisCommand("p", position=hz, velocity=-0.1, goal=hz - 0.12))
    for _ in range(1500):
        be.step()
    cls, words = be.failure_cause()
    assert cls == "unseen_contact" and words.startswith("hand/")
    assert be.unseen_contacts() and be.unseen_contacts()[0]["max_force"] > 1.0


def test_the_report_counts_and_names_the_added_tip_sensors(cli):
    code, out, _ = cli("report", str(TASKS / "childproof_cap.prim"), "--hand", str(HANDS["allegro"]))
    assert code == 0 and "| allegro_right | no" in out
    code, out, _ = cli("report", str(TASKS / "childproof_cap.prim"), "--hand", str(HANDS["allegro"]), "--tip-sensors")
    assert code == 0 and "| allegro_right | yes" in out
    assert "added in simulation (--tip-sensors): allegro_right: a fingertip force sensor on ff" in out


def test_a_model_with_its_own_fingertip_force_sensors_uses_them():
    path = ROOT / "tests" / "data" / "two_finger_hand.xml"
    p = _plan("childproof_cap.prim", path)  # feasible without --tip-sensors: the model senses force
    assert p.problem is None and p.simulated["added_sensors"] == []
    scene = ProbeScene(palm=(0.0, 0.0, 0.10), wall_x=0.3, table_z=0.02)
    fingers = (SimFinger("f1", "a", ("x", "y", "z"), (0.03, 0.0, -0.06)),
               SimFinger("f2", "b", ("x", "y", "z"), (-0.03, 0.0, -0.06)))
    be = ArticulatedBackend(scene, SimHand("h", fingers), path, joints(path), 0, tip_sensors=False)
    assert be.layout.tip_sensors == {} and be.layout.own_sensors["f1"][0] == "hand/a_force"
    be.start()
    z0 = be.position("f1")[2]
    be.command("f1", "z", AxisCommand("p", position=z0, velocity=-0.02, goal=0.0))
    for k in range(2500):
        be.step()
        if k > 20 and be.force("f1")[2] < -0.2:  # past the sensor's start-up transient (0.3 N)
            break
    be.command("f1", "z", AxisCommand("f", force=-1.0))
    sensed = []
    for _ in range(300):
        be.step()
        sensed.append(be.force("f1")[2])
    assert abs(np.mean(sensed[50:]) + 1.0) < 0.05
    m, d = be.model, be.data
    table = m.geom("table").id
    pushed = 0.0
    f6 = np.zeros(6)
    for k in range(d.ncon):
        if table in (d.contact[k].geom[0], d.contact[k].geom[1]):
            mujoco.mj_contactForce(m, d, k, f6)
            pushed += f6[0]
    assert 0.8 < pushed < 1.2  # the physics: the tip pushes the table with about the command


def test_an_articulated_fingertip_lands_on_a_towel_flap_and_holds_it():
    """The tips collide with the geoms only fingertips touch (the flap boxes, collision bit 2),
    as the rig's do, and the towel scene counts them as fingertips for its `held` verdict."""
    p = _plan("towel_picking.prim", HANDS["allegro"], tip_sensors=True)
    k = p.scene.kit()
    scene = k.make_scene(0)
    be = ArticulatedBackend(scene, k.make_hand(p.spec), p.hand_path, joints(p.hand_path), 0,
                            tip_sensors=True, plane=p.program.plane)
    m, d = be.model, be.data
    be.start()
    assert not scene.held(m, d)
    x, _, z = be.position("f1")
    be.command("f1", "x", AxisCommand("p", position=x, velocity=0.1, goal=0.025))  # over the flap
    for _ in range(400):
        be.step()
    be.command("f1", "z", AxisCommand("p", position=z, velocity=-0.04, goal=-0.05))
    for _ in range(1500):
        be.step()
        if be.force("f1")[2] < -0.3:
            break
    tip = m.geom(be.layout.tip_geoms["f1"]).id
    touched = {m.geom(int(c.geom2 if c.geom1 == tip else c.geom1)).name
               for c in d.contact[:d.ncon] if tip in (c.geom1, c.geom2)}
    assert any(n.endswith("_flapbox") for n in touched), touched
    assert scene.held(m, d)


@pytest.mark.parametrize("name", sorted(HANDS))
def test_parked_fingers_do_not_press_into_other_fingers(name):
    """The unused fingers are parked curled, but uncurled where they would overlap a finger
    (the Shadow's ring and little fingers at 90 % of their range press into each other with
    kilonewtons); a parked finger may rest on the palm."""
    from primdsl.sim.articulated.mount import PARK_FRACTION, nominal_angle

    path = HANDS[name]
    scene = ProbeScene(palm=(0.0, 0.0, 0.10), wall_x=0.3, table_z=0.02)
    be = backend(scene, (SimFinger("f1", "ff", ("x", "y", "z"), (0.03, 0.0, -0.06)),
                         SimFinger("f2", "mf", ("x", "y", "z"), (-0.03, 0.0, -0.06))), path)
    m, d = be.model, be.data
    owner = {}
    for f in import_mjcf(path).fingers:
        tops = {m.body(m.jnt_bodyid[m.joint("hand/" + j).id]).id for j in f.joints}
        for b in range(m.nbody):
            a = b
            while a > 0 and a not in tops:
                a = int(m.body_parentid[a])
            if a > 0:
                owner[b] = f.name
    be.start()
    for _ in range(100):
        be.step()
    f6 = np.zeros(6)
    worst = 0.0
    for i in range(d.ncon):
        c = d.contact[i]
        a, b = (owner.get(int(m.geom_bodyid[g])) for g in (c.geom1, c.geom2))
        if a is not None and b is not None:
            mujoco.mj_contactForce(m, d, i, f6)
            worst = max(worst, float(f6[0]))
    assert worst < 5.0, f"parked fingers press on fingers with {worst:.0f} N"
    curled = [j for j, q in be.layout.park.items()
              if m.jnt_limited[m.joint(j).id] and abs(q - nominal_angle(*m.jnt_range[m.joint(j).id], PARK_FRACTION)) < 1e-9
              and nominal_angle(*m.jnt_range[m.joint(j).id], PARK_FRACTION) != 0.0]
    assert curled, "no parked joint is curled any more"


def test_the_reach_check_steps_the_fingers_the_run_has(monkeypatch):
    """The compile-time reach check and the run agree on each tip's radius and shape: the
    cap's roll moves a round tip on its arc in both (a pad's straight line would move it
    elsewhere)."""
    import primdsl.runtime as runtime
    from primdsl import api
    from primdsl.sim.articulated import reachability

    seen = {}
    real = runtime.run_program

    def spy(program, backend, **kw):
        seen.update({f.name: f for f in backend.fingers()})
        return real(program, backend, **kw)

    monkeypatch.setattr(runtime, "run_program", spy)
    reachability.check(api.load(TASKS / "childproof_cap.prim"), HANDS["allegro"])
    assert {"F0", "F1"} <= set(seen)
    for f in ("F0", "F1"):
        assert seen[f].tip_flat == () and seen[f].tip_radius == pytest.approx(0.012, abs=0.002)


@pytest.mark.parametrize("name", sorted(HANDS))
def test_the_mount_leaves_every_home_its_reach_margin(name, monkeypatch):
    """The cap's homes are at least REACH_MARGIN inside each finger's longest reach from its
    first joint: the Shadow is moved toward them (its first finger was straight at the end
    of a stroke), the Allegro has the margin where the tips' centroid puts it."""
    from primdsl.sim.articulated import mount

    moved = []
    shift = mount._reach_shift
    monkeypatch.setattr(mount, "_reach_shift", lambda *a: moved.append(shift(*a)) or moved[-1])
    p = _plan("childproof_cap.prim", HANDS[name], tip_sensors=True)
    k = p.scene.kit()
    be = ArticulatedBackend(k.make_scene(0), k.make_hand(p.spec), p.hand_path, joints(p.hand_path), 0,
                            tip_sensors=True)
    m, d = be.model, be.data
    for f in be.layout.fingers:
        anchor = d.xanchor[m.joint(f.joints[0]).id]
        longest = np.linalg.norm(be.reach[f.task] + be.origin + be.palm_home - anchor, axis=1).max()
        home = d.site_xpos[m.site(f"home_{f.task}").id]
        assert longest - np.linalg.norm(home - anchor) > mount.REACH_MARGIN - 0.001
    assert (np.linalg.norm(moved[0]) > 0.005) == (name == "shadow")


def test_a_force_axis_whose_object_gives_way_lets_its_integral_go():
    """A press builds its integral on the table; the table gives way (its collisions off) and
    the tip runs the way the force error pushes it: the integral decays instead of driving
    the tip on (a freed cap was launched with it)."""
    from primdsl.sim.articulated.backend import ArticulatedGains

    left = {}
    for speed in (0.02, math.inf):
        scene = ProbeScene(palm=(0.0, 0.0, 0.10), wall_x=0.3, table_z=0.02)
        fingers = (SimFinger("f1", "ff", ("x", "y", "z"), (0.03, 0.0, -0.06)),
                   SimFinger("f2", "mf", ("x", "y", "z"), (-0.03, 0.0, -0.06)))
        be = ArticulatedBackend(scene, SimHand("h", fingers), HANDS["allegro"], joints(HANDS["allegro"]), 0,
                                tip_sensors=True, control=ArticulatedGains(windup_speed=speed))
        be.start()
        z0 = be.position("f1")[2]
        be.command("f1", "z", AxisCommand("p", position=z0, velocity=-0.02, goal=0.025))
        for _ in range(1500):
            be.step()
            if be.force("f1")[2] < -0.2:
                break
        be.command("f1", "z", AxisCommand("f", force=-2.5))
        i = be._finger_ch["f1"]["z"]
        be.model.geom_contype[be.model.geom("table").id] = 0
        be.model.geom_conaffinity[be.model.geom("table").id] = 0
        be._fint[i] = -1.0  # as a press against a stiff rim leaves it
        for _ in range(100):
            be.step()
        left[speed] = be._fint[i]
    assert abs(left[0.02]) < 0.1 and left[math.inf] < -0.9


def test_a_scene_file_judges_an_articulated_hands_own_fingertips():
    """A data scene's verdict measures a finger at the hand's fingertip (the backend tells
    the scene its tip geoms): before, a scene file on an MJCF hand found no `tip_f2` and
    every trial ended `verdict_error`."""
    from primdsl.sim.run import run_trial

    p = _plan("sheet.prim", HANDS["allegro"], tip_sensors=True)
    r = run_trial(p, 0, max_time=0.05)
    assert "verdict failed" not in r.detail, r.detail
    assert {"position(f2).x", "position(f2).z"} <= set(r.measures)
    assert 0.0 < r.measures["position(f2).z"] < 0.1  # the tip over the table, in metres



@dataclass
class BallScene(ProbeScene):
    """The probe scene plus a fixed 10 mm ball at `ball` (task frame, metres)."""

    ball: tuple[float, float, float] = (0.0, 0.0, -1.0)

    def build(self, spec):
        super().build(spec)
        spec.worldbody.add_geom(name="ball", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.01, 0, 0], pos=list(self.ball))


def _ball_on_a_link(plane=None, **gains):
    """Per gain set: the ball's mean contact force over 0.5-1 s, how far f1's tip moved, the
    palm's follow offset, the ball's contact normal (toward the link). The ball is pressed
    1 mm into the Allegro f1's proximal link, on its face whose normal the finger's
    null-space motion moves it along (without a plane); the fingertip's p axes hold where
    it starts."""
    from primdsl.sim.articulated.backend import ArticulatedGains

    path = HANDS["allegro"]
    fingers = (SimFinger("f1", "ff", ("x", "y", "z"), (0.03, 0.0, -0.06)),
               SimFinger("f2", "mf", ("x", "y", "z"), (-0.03, 0.0, -0.06)))

    def make(ball, control):
        be = ArticulatedBackend(BallScene(palm=(0.0, 0.0, 0.10), wall_x=0.3, table_z=-0.2, ball=ball),
                                SimHand("h", fingers), path, joints(path), 0, tip_sensors=True, control=control,
                                plane=plane)
        be.start()
        return be

    be = make((0.0, 0.0, -1.0), ArticulatedGains())
    m, d = be.model, be.data
    g = next(g for g in range(m.ngeom) if m.body(int(m.geom_bodyid[g])).name == "hand/ff_proximal"
             and m.geom_contype[g])
    half = float(m.geom_size[g, 0])  # the link box's half width along its local x, its face's normal
    normal = d.geom_xmat[g].reshape(3, 3)[:, 0].copy()
    ball = tuple(d.geom_xpos[g] + (half + 0.01 - 0.001) * normal)
    out = {}
    for name, kw in gains.items():
        be = make(ball, ArticulatedGains(**kw))
        m, d = be.model, be.data
        tip0 = np.array(be.position("f1"))
        for k, a in enumerate("xyz"):
            if plane is None or a in plane:
                be.command("f1", a, AxisCommand("p", position=float(tip0[k])))
        bid = m.geom("ball").id
        f6 = np.zeros(6)
        forces = []
        for t in range(1000):
            be.step()
            if t >= 500:
                forces.append(0.0)
                for k in range(d.ncon):
                    if bid in d.contact.geom[k]:
                        mujoco.mj_contactForce(m, d, k, f6)
                        forces[-1] += f6[0]
        out[name] = (float(np.mean(forces)), float(np.linalg.norm(np.array(be.position("f1")) - tip0)),
                     np.array(be.follow), -normal)
    return out


def test_a_link_pressed_on_a_ball_is_pushed_off_while_the_tip_holds():
    """Link-contact avoidance in the null space: the posture alone holds the link on the ball
    (about 0.8 N in every scan), the push (`link_push`) takes it off (a few hundredths of a
    newton on average) while the fingertip stays at its target."""
    out = _ball_on_a_link(off={"link_push": 0.0, "link_palm_speed": 0.0}, push={"link_push": 2.0, "link_palm_speed": 0.0})
    assert out["off"][0] > 0.4, out  # the posture holds the link on the ball
    assert out["push"][0] < 0.2 * out["off"][0], out  # pushed off
    assert out["push"][1] < 0.001, out  # the fingertip stays at its target


def test_the_palm_moves_away_from_a_link_contact_within_the_reach():
    """Link-contact avoidance by the palm (`link_palm_speed`, a task in a plane): while a
    link touches the ball the palm's follow offset moves along the contact's normal (away
    from the ball), and not without it or without the plane."""
    out = _ball_on_a_link(plane="xz", still={"link_push": 0.0, "link_palm_speed": 0.0},
                          palm={"link_push": 0.0, "link_palm_speed": 0.02})
    assert np.abs(out["still"][2]).max() < 1e-9, out
    moved, normal = out["palm"][2], out["palm"][3]
    assert moved @ normal > 0.002, out  # millimetres away from the ball
    assert out["palm"][0] < 0.5 * out["still"][0], out
    assert np.abs(_ball_on_a_link(palm={"link_push": 0.0, "link_palm_speed": 0.02})["palm"][2]).max() < 1e-9
