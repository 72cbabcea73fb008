"""An MJCF hand model put into a scene's MjSpec (`build_articulated`): the palm on the rig's
gravity-compensated arm in the mount `choose_mount` picks, the mapped fingers driven as
joint torques through task-space site actuators at their control points (`tip_point`),
the others parked. The build order and what each piece is for: docs/articulated.md.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import field
from pathlib import Path

import mujoco
import numpy as np

from primdsl.records import record
from primdsl.sim.rig import AXIS_INDEX, Channel, RigGains, RigLayout, _contact_sensor, _slide
from primdsl.sim.scene import SimHand

PREFIX = "hand/"
#: N m, a joint's torque limit when the model gives no actuator force range (the Allegro's
#: motors stall at about 0.7 N m)
DEFAULT_TORQUE_LIMIT = 0.7
#: fraction of a one-sided joint range (from its lower end) of the nominal posture
NOMINAL_FRACTION = 0.4
#: a planar task's nominal posture: fraction of a one-sided joint range (from its lower
#: end) of each mapped finger's last joint, less bent than the others (the towel on the
#: Allegro, seeds 0-39: 35 of 40 against 28 at `NOMINAL_FRACTION`)
PLANAR_LAST_FRACTION = 0.3
#: fraction of a one-sided joint range of the parked (curled) posture of unused fingers
PARK_FRACTION = 0.9
#: fraction of the model's joint damping the controller cancels on the mapped fingers'
#: joints (a velocity feedback in C): a heavily damped finger presses slowly otherwise
DAMPING_COMPENSATION = 0.8
#: a pad finger (a scene's capsule tip) is controlled at its tip geom's centre (else its end cap)
PAD_CENTRE = False
_UNIT = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


@record(kw_only=False)
class FingerModel:
    """A mapped finger in the built model."""

    task: str  # task finger name
    hand_finger: str  # the profile's (imported) finger name
    joints: tuple[str, ...]  # model joint names (prefixed)
    tip_body: str
    tip_geom: str
    site: str  # control point
    radius: float  # m, the tip's end-cap radius
    torque_limits: tuple[float, ...]
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)  # the tip's axis, tip body frame
    pad_axis: str | None = None  # a pad finger: the task axis its tip's axis lies along


@record(kw_only=False)
class ArticulatedLayout(RigLayout):
    """`RigLayout` plus what the articulated controller needs."""

    model_path: str = ""
    fingers: tuple[FingerModel, ...] = ()
    mount_quat: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    hand_joints: tuple[str, ...] = ()  # every joint of the hand model (prefixed)
    park: dict[str, float] = field(default_factory=dict)  # joint -> parked angle (unused joints)
    nominal: dict[str, float] = field(default_factory=dict)  # joint -> nominal angle (mapped)
    added_sensors: tuple[str, ...] = ()
    #: finger -> (the model's own sensor, its kind "force" | "touch", its site): read where
    #: no tip sensor was added
    own_sensors: dict[str, tuple[str, str, str]] = field(default_factory=dict)
    hand_bodies: tuple[str, ...] = ()
    coupled: tuple[tuple[str, str], ...] = ()
    homes: dict[str, tuple[float, float, float]] = field(default_factory=dict)  # task finger -> home used
    plane: str | None = None  # the task's plane: the fingers are offered its axes only


def _one_sided(lo: float, hi: float) -> bool:
    return not (lo < 0.0 < hi and abs(lo + hi) < 0.3 * (hi - lo))


def nominal_angle(lo: float, hi: float, fraction: float) -> float:
    """0 for a joint whose range is about symmetric around 0 (a side joint), else
    `fraction` of the range from its lower end (a flexion joint, bent a little)."""
    return lo + fraction * (hi - lo) if _one_sided(lo, hi) else 0.0


def _rotations() -> list[np.ndarray]:
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            r = np.zeros((3, 3))
            for i, (p, s) in enumerate(zip(perm, signs)):
                r[i, p] = s
            if np.linalg.det(r) > 0:
                out.append(r)
    return out


def _mat2quat(r: np.ndarray) -> list[float]:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, r.reshape(9).astype(float))
    return q.tolist()


def choose_mount(tips: np.ndarray, root: np.ndarray, homes: np.ndarray) -> np.ndarray:
    """The axis-aligned rotation (one of 24) that lays the tips (model frame, nominal
    posture) out as the homes are (relative to their centroids) and points the fingers
    (root -> tip centroid) where the homes lie from the palm; least squares."""
    tc, hc = tips.mean(axis=0), homes.mean(axis=0)
    d_model = tc - root
    d_model /= max(np.linalg.norm(d_model), 1e-9)
    d_home = hc / max(np.linalg.norm(hc), 1e-9)
    best, score = None, math.inf
    for r in _rotations():
        lay = float(((tips - tc) @ r.T - (homes - hc)).__pow__(2).sum())
        point = 1.0 - float((r @ d_model) @ d_home)
        s = lay + 0.01 * point
        if s < score - 1e-12:
            best, score = r, s
    return best


def tip_point(model: mujoco.MjModel, data: mujoco.MjData, geom: int, joint: int,
              pad: bool = False) -> tuple[np.ndarray, float, np.ndarray]:
    """The control point of a fingertip (world), its radius and its axis (world unit
    vector from the finger's last joint outward along the tip).

    End contact (``pad`` False, a scene's sphere tips): the centre of the tip geom's end
    cap, the end farthest from the finger's last joint: for a sphere its centre; for a
    capsule the centre of its outer cap; else the geom's bounding box's outer face along
    the axis that points away from the joint, moved back by the box's smaller half width.
    Pad contact (``pad`` True, a scene's capsule pads touching with their side): the
    geom's centre (a box's or mesh's bounding-box centre); the radius is the same."""
    gx = data.geom_xpos[geom].copy()
    gm = data.geom_xmat[geom].reshape(3, 3)
    anchor = data.xanchor[joint].copy()
    u = gx - anchor
    u /= max(np.linalg.norm(u), 1e-9)
    gtype = model.geom_type[geom]
    size = model.geom_size[geom]
    if gtype == mujoco.mjtGeom.mjGEOM_SPHERE:
        return gx, float(size[0]), u
    if gtype == mujoco.mjtGeom.mjGEOM_CAPSULE:
        ax = gm[:, 2]
        sign = 1.0 if ax @ u >= 0 else -1.0
        return (gx if pad else gx + sign * float(size[1]) * ax), float(size[0]), sign * ax
    centre = model.geom_aabb[geom, :3]
    half = model.geom_aabb[geom, 3:]
    local = gm.T @ u
    k = int(np.argmax(np.abs(local)))
    sign = 1.0 if local[k] >= 0 else -1.0
    r = float(min(half[j] for j in range(3) if j != k))
    p_local = centre.copy()
    if not pad:
        p_local[k] += sign * (half[k] - r)
    return gx + gm @ p_local, r, sign * gm[:, k]


def _joint_limit(child: mujoco.MjModel) -> dict[int, float]:
    """Joint id -> torque limit from the model's actuators (force range x transmission)."""
    out: dict[int, float] = {}
    for a in range(child.nu):
        if not child.actuator_forcelimited[a]:
            continue
        f = float(max(abs(child.actuator_forcerange[a, 0]), abs(child.actuator_forcerange[a, 1])))
        g = abs(float(child.actuator_gear[a, 0])) or 1.0
        trn, tid = int(child.actuator_trntype[a]), int(child.actuator_trnid[a, 0])
        if trn == mujoco.mjtTrn.mjTRN_JOINT:
            out[tid] = max(out.get(tid, 0.0), f * g)
        elif trn == mujoco.mjtTrn.mjTRN_TENDON:
            adr, num = child.tendon_adr[tid], child.tendon_num[tid]
            for w in range(adr, adr + num):
                if child.wrap_type[w] == mujoco.mjtWrap.mjWRAP_JOINT:
                    j = int(child.wrap_objid[w])
                    out[j] = max(out.get(j, 0.0), f * g * abs(float(child.wrap_prm[w])))
    return out


def _actuated_joints(child: mujoco.MjModel, a: int) -> list[int]:
    trn, tid = int(child.actuator_trntype[a]), int(child.actuator_trnid[a, 0])
    if trn == mujoco.mjtTrn.mjTRN_JOINT:
        return [tid]
    if trn == mujoco.mjtTrn.mjTRN_TENDON:
        adr, num = child.tendon_adr[tid], child.tendon_num[tid]
        return [int(child.wrap_objid[w]) for w in range(adr, adr + num) if child.wrap_type[w] == mujoco.mjtWrap.mjWRAP_JOINT]
    return []


def _leaf(child: mujoco.MjModel, body: int) -> int:
    """Follow single children down from `body` to the finger's last body."""
    while True:
        kids = [b for b in range(child.nbody) if child.body_parentid[b] == body and b != body]
        if len(kids) != 1:
            return body
        body = kids[0]


def _collision_geoms(child: mujoco.MjModel, body: int) -> list[int]:
    return [g for g in range(child.ngeom) if child.geom_bodyid[g] == body
            and (child.geom_contype[g] or child.geom_conaffinity[g])]


@record(kw_only=False)
class _ModelFinger:
    name: str
    joints: tuple[int, ...]  # child joint ids
    tip_body: int
    tip_geom: int


def _model_fingers(child: mujoco.MjModel, profile_fingers: dict[str, tuple[str, ...]]) -> dict[str, _ModelFinger]:
    out = {}
    for name, joints in profile_fingers.items():
        ids = tuple(child.joint(j).id for j in joints)
        last = child.jnt_bodyid[ids[-1]]
        leaf = _leaf(child, int(last))
        body = leaf
        geoms = _collision_geoms(child, body)
        while not geoms and body != last:
            body = int(child.body_parentid[body])
            geoms = _collision_geoms(child, body)
        if not geoms:
            raise ValueError(f"finger {name} of the hand model has no collision geom at its tip")
        geom = max(geoms, key=lambda g: float(np.prod(child.geom_aabb[g, 3:])) + (1.0 if child.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE else 0.0))
        out[name] = _ModelFinger(name, ids, body, geom)
    return out


def _finger_bodies(child: mujoco.MjModel, finger: "_ModelFinger") -> set[int]:
    first = int(child.jnt_bodyid[finger.joints[0]])
    out = set()
    for b in range(child.nbody):
        a = b
        while a > 0 and a != first:
            a = int(child.body_parentid[a])
        if a == first:
            out.add(b)
    return out


def _own_sensors(child: mujoco.MjModel, child_spec: mujoco.MjSpec,
                 fingers: dict[str, "_ModelFinger"]) -> dict[str, tuple[str, str, str]]:
    """Per mapped finger the model's own force (preferred) or touch sensor on a site of the
    finger's bodies nearest its tip: (prefixed sensor name, kind, prefixed site name)."""
    kinds = {int(mujoco.mjtSensor.mjSENS_FORCE): "force", int(mujoco.mjtSensor.mjSENS_TOUCH): "touch"}
    out = {}
    for task, fm in fingers.items():
        bodies = _finger_bodies(child, fm)
        best = None
        for k in range(child.nsensor):
            kind = kinds.get(int(child.sensor_type[k]))
            if kind is None or int(child.sensor_objtype[k]) != int(mujoco.mjtObj.mjOBJ_SITE):
                continue
            site = int(child.sensor_objid[k])
            body = int(child.site_bodyid[site])
            if body not in bodies:
                continue
            depth, a = 0, body
            while a > 0:
                a, depth = int(child.body_parentid[a]), depth + 1
            rank = (depth, kind == "force")
            if best is None or rank > best[0]:
                best = (rank, k, kind, site)
        if best is not None:
            _, k, kind, site = best
            spec_sensor = child_spec.sensors[k]
            if not spec_sensor.name:
                spec_sensor.name = f"own_{task}"
            site_name = child.site(site).name or f"own_{task}_site"
            if not child.site(site).name:  # by its rank among its body's sites
                body = int(child.site_bodyid[site])
                rank = [x for x in range(child.nsite) if child.site_bodyid[x] == body].index(site)
                child_spec.body(child.body(body).name).sites[rank].name = site_name
            out[task] = (PREFIX + spec_sensor.name, kind, PREFIX + site_name)
    return out


def _park_angle(child: mujoco.MjModel, j: int, finger: bool) -> float:
    """Where an unused joint is held: a finger's joint curled (`PARK_FRACTION` of a
    one-sided range, 0 for a side joint), any other joint (a wrist) at 0 within its range."""
    if not child.jnt_limited[j]:
        return 0.0
    lo, hi = (float(v) for v in child.jnt_range[j])
    if finger:
        return nominal_angle(lo, hi, PARK_FRACTION)
    return min(max(0.0, lo), hi)


#: the fractions of its range an unused finger's flexion joints are tried at, most curled first
PARK_STEPS = (PARK_FRACTION, 0.6, 0.3, 0.0)


def _park_clear(child: mujoco.MjModel, data: mujoco.MjData, posture: dict[int, float],
                fingers: dict[str, list[int]], unused: set[str]) -> dict[int, float]:
    """Park angles of the unused fingers (joint id -> angle) such that no parked finger
    overlaps a finger: an unused finger whose bodies overlap those of a finger, itself
    included (the Shadow's ring and little fingers, curled to `PARK_FRACTION`, press into
    each other with kilonewtons), is uncurled step by step (`PARK_STEPS`), the deepest
    overlap first. A finger touching the palm (the Allegro's thumb tip) is left as it is."""
    posture = dict(posture)
    owner: dict[int, str] = {}
    for name, js in fingers.items():
        tops = {int(child.jnt_bodyid[j]) for j in js}
        for b in range(child.nbody):
            if _under(child, b, tops):
                owner[b] = name
    step = {name: 0 for name in unused}
    for _ in range(len(PARK_STEPS) * max(1, len(unused))):
        _set_posture(child, data, posture)
        mujoco.mj_forward(child, data)
        depth: dict[str, float] = {}
        for i in range(data.ncon):
            c = data.contact[i]
            a, b = (owner.get(int(child.geom_bodyid[g])) for g in (c.geom1, c.geom2))
            if c.dist >= 0 or a is None or b is None:
                continue
            for name in sorted({a, b}):
                if name in unused and step[name] + 1 < len(PARK_STEPS):
                    depth[name] = max(depth.get(name, 0.0), -float(c.dist))
        if not depth:
            break
        name = max(sorted(depth), key=depth.__getitem__)  # a tie: the first name
        step[name] += 1
        for j in fingers[name]:
            if child.jnt_limited[j]:
                posture[j] = nominal_angle(*child.jnt_range[j], PARK_STEPS[step[name]])
    return {j: posture[j] for name in unused for j in fingers[name]}


def _under(child: mujoco.MjModel, body: int, tops: set[int]) -> bool:
    """Whether `body` is one of `tops` or below one of them."""
    while body > 0:
        if body in tops:
            return True
        body = int(child.body_parentid[body])
    return False


def _spec_geom(child_spec: mujoco.MjSpec, child: mujoco.MjModel, geom: int):
    """The spec's geom of compiled geom id `geom` (by name, else by its rank in its body)."""
    name = child.geom(geom).name
    if name:
        return child_spec.geom(name)
    body = int(child.geom_bodyid[geom])
    rank = [g for g in range(child.ngeom) if child.geom_bodyid[g] == body].index(geom)
    return child_spec.body(child.body(body).name).geoms[rank]


def _set_posture(child: mujoco.MjModel, data: mujoco.MjData, angles: dict[int, float]) -> None:
    data.qpos[:] = child.qpos0
    for j, a in angles.items():
        data.qpos[child.jnt_qposadr[j]] = a
    mujoco.mj_kinematics(child, data)


#: m, how far inside its longest reach (from its first joint) every home is: room for the
#: task's strokes beyond the home (the mount moves the hand toward the homes until it is)
REACH_MARGIN = 0.015
#: m, the farthest the mount moves the hand for the margin
REACH_SHIFT_MAX = 0.03


def _reach_shift(child: mujoco.MjModel, data: mujoco.MjData, fingers: list["_ModelFinger"], r: np.ndarray,
                 shift: np.ndarray, homes: np.ndarray, posture: dict[int, float]) -> np.ndarray:
    """The move of the hand (palm frame) along the line from the fingers' first joints to
    the homes (their centroids) that puts every home `REACH_MARGIN` inside its finger's
    longest reach: the largest distance from the first joint's anchor to the control point
    over 1000 postures drawn in the joint ranges (a fixed draw). Zero where every home
    already is; the least move that makes it so, at most `REACH_SHIFT_MAX`."""
    rng = np.random.default_rng(0)
    anchors, reach = [], []
    for fm in fingers:
        _set_posture(child, data, posture)
        anchor = data.xanchor[fm.joints[0]].copy()
        lo = np.array([child.jnt_range[j, 0] for j in fm.joints])
        hi = np.array([child.jnt_range[j, 1] for j in fm.joints])
        longest = 0.0
        for q in lo + (hi - lo) * rng.random((1000, len(fm.joints))):
            for j, a in zip(fm.joints, q):
                data.qpos[child.jnt_qposadr[j]] = a
            mujoco.mj_kinematics(child, data)
            tip = tip_point(child, data, fm.tip_geom, fm.joints[-1])[0]
            longest = max(longest, float(np.linalg.norm(tip - anchor)))
        anchors.append(r @ anchor + shift)
        reach.append(longest)
    _set_posture(child, data, posture)
    anchors_p = np.array(anchors)
    u = homes.mean(axis=0) - anchors_p.mean(axis=0)
    u /= max(float(np.linalg.norm(u)), 1e-9)

    def margin(s: float) -> float:
        return min(L - float(np.linalg.norm(h - (a + s * u))) for a, h, L in zip(anchors_p, homes, reach))

    for s in np.arange(0.0, REACH_SHIFT_MAX + 1e-9, 0.0005):
        if margin(float(s)) >= REACH_MARGIN:
            return float(s) * u
    return REACH_SHIFT_MAX * u


def build_articulated(spec: mujoco.MjSpec, hand: SimHand, model_path: str | Path,
                      finger_joints: dict[str, tuple[str, ...]], origin: np.ndarray,
                      palm_home: tuple[float, float, float], gains: RigGains = RigGains(), *,
                      tip_sensors: bool = False, plane: str | None = None) -> ArticulatedLayout:
    """Add the arm, the hand model and the controller's actuators to `spec`; see the module
    docstring. `hand` gives the mapped fingers (task name, hand finger, home);
    `finger_joints` each profile finger's model joints (`primdsl.hands.import_mjcf`)."""
    model_path = Path(model_path)
    origin = np.asarray(origin, float)
    used = [f for f in hand.fingers if f.used]
    child_spec = mujoco.MjSpec.from_file(str(model_path))
    child = child_spec.compile()
    cdata = mujoco.MjData(child)
    mf = _model_fingers(child, {f.hand_finger: finger_joints[f.hand_finger] for f in used})
    limits = _joint_limit(child)
    hinge = [j for j in range(child.njnt) if int(child.jnt_type[j]) in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))]
    used_joints = {j for f in mf.values() for j in f.joints}
    nominal = {j: nominal_angle(*child.jnt_range[j], NOMINAL_FRACTION) if child.jnt_limited[j] else 0.0 for j in hinge}
    if plane and len(plane) == 2:  # a planar task: each mapped finger's last joint less bent
        for f in mf.values():
            j = f.joints[-1]
            if child.jnt_limited[j]:
                nominal[j] = nominal_angle(*child.jnt_range[j], PLANAR_LAST_FRACTION)
    finger_of_profile = {child.joint(j).id for js in finger_joints.values() for j in js}
    park_ids = {j: _park_angle(child, j, j in finger_of_profile) for j in hinge if j not in used_joints}
    ids = {name: [child.joint(j).id for j in js] for name, js in finger_joints.items()}
    unused = {name for name, js in ids.items() if not used_joints & set(js)}
    park_ids.update(_park_clear(child, cdata, {**nominal, **park_ids}, ids, unused))
    # the mount: tips at the nominal posture (model frame) against the homes (palm frame)
    _set_posture(child, cdata, {**nominal, **park_ids})
    tips, radii, axes = {}, {}, {}
    for f in used:
        m = mf[f.hand_finger]
        tips[f.name], radii[f.name], axes[f.name] = tip_point(child, cdata, m.tip_geom, m.joints[-1],
                                                              pad=PAD_CENTRE and f.tip == "capsule")
    root = int(child.body_rootid[mf[used[0].hand_finger].tip_body])
    root_pos = cdata.xpos[root].copy()
    tp = np.array([tips[f.name] for f in used])
    hp = np.array([f.home for f in used], dtype=float)
    normal = next((k for k in range(3) if plane and "xyz"[k] not in plane), None) if plane and len(plane) == 2 else None
    if normal is not None and len(used) > 1:
        # a planar task: the fingers side by side across the plane, each with its whole
        # flexion workspace in it; their homes across the plane are where the hand has them
        hc = hp.mean(axis=0)
        spread = np.array([hc + (k - (len(used) - 1) / 2) * 0.04 * np.eye(3)[normal] for k in range(len(used))])
        r = choose_mount(tp, root_pos, spread)
        nat = tp @ r.T
        hp[:, normal] = hc[normal] + nat[:, normal] - nat[:, normal].mean()
    else:
        r = choose_mount(tp, root_pos, hp) if len(used) > 1 else np.eye(3)
    # where the root goes (relative to the carriage): tip centroid onto the home centroid,
    # then (not for a planar task: its palm follows the fingers in the plane) toward the
    # homes until each has its reach margin
    shift = hp.mean(axis=0) - (tp @ r.T).mean(axis=0)
    if normal is None:
        shift = shift + _reach_shift(child, cdata, [mf[f.hand_finger] for f in used], r, shift, hp,
                                     {**nominal, **park_ids})

    # the arm (the rig's), then the hand on it
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    palm_world = origin + np.asarray(palm_home, float)
    carriage = spec.worldbody.add_body(name="palm", pos=palm_world.tolist(), gravcomp=1.0,
                                       explicitinertial=True, mass=gains.palm_mass, inertia=[0.002] * 3)
    channels: list[Channel] = []
    for axis in hand.arm_axes:
        joint = f"palm_{axis}"
        _slide(carriage, joint, axis, travel=1.0, armature=0.0, limit=gains.default_palm_force_limit)
        channels.append(Channel(joint, axis, None, gains.palm_kp, gains.palm_kv, gains.palm_force_damping, joint, False))

    # the child: its actuators on mapped joints go; coupled joints of a mapped finger are tied
    coupled: list[tuple[str, str]] = []
    jname = {j: child.joint(j).name for j in range(child.njnt)}
    for a in reversed(range(child.nu)):
        js = _actuated_joints(child, a)
        if used_joints & set(js):
            if len(js) > 1:
                coupled += [(jname[js[0]], jname[k]) for k in js[1:]]
            name = child.actuator(a).name
            child_spec.delete(child_spec.actuator(name) if name else child_spec.actuators[a])
    for b in child_spec.bodies:
        b.gravcomp = 1.0
    for j in child_spec.joints:
        cid = child.joint(j.name).id if j.name else None
        j.actgravcomp = 1
        if cid is not None and cid in used_joints:
            lim = limits.get(cid, DEFAULT_TORQUE_LIMIT)
            j.actfrcrange = [-lim, lim]
            j.actfrclimited = mujoco.mjtLimited.mjLIMITED_TRUE
    for a, b in coupled:
        child_spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=a, name2=b, data=[0, 1] + [0] * 10)
    tip_geoms: dict[str, str] = {}
    for f in used:
        m = mf[f.hand_finger]
        g = _spec_geom(child_spec, child, m.tip_geom)
        if not g.name:
            g.name = f"tip_{f.name}_geom"
        g.priority = 1
        g.solref = list(gains.tip_solref)
        g.solimp = list(gains.tip_solimp) + [0.5, 2.0]
        g.condim = 3
        g.friction = [f.friction, 0.005, 0.0001]
        # the rig's collision bits: bit 2 is the scene geoms only fingertips touch (the towels' flap boxes)
        g.contype, g.conaffinity = int(g.contype) | 3, int(g.conaffinity) | 3
        tip_geoms[f.name] = PREFIX + g.name
        # the control point, in the tip body's frame
        bx, bm = cdata.xpos[m.tip_body], cdata.xmat[m.tip_body].reshape(3, 3)
        local = bm.T @ (tips[f.name] - bx)
        child_spec.body(child.body(m.tip_body).name).add_site(name=f"tip_{f.name}", pos=local.tolist(), size=[0.002, 0, 0],
                                               rgba=[1, 0.2, 0.2, 1], group=4)
    own = _own_sensors(child, child_spec, {f.name: mf[f.hand_finger] for f in used}) if not tip_sensors else {}
    root_body = child_spec.body(child.body(root).name)
    for opt in ("cone", "impratio", "integrator", "timestep"):  # the scene's options rule: no conflict
        setattr(child_spec.option, opt, getattr(spec.option, opt))
    frame = carriage.add_frame(pos=shift.tolist(), quat=_mat2quat(r))
    frame.attach_body(root_body, PREFIX, "")

    tip_sensors_d: dict[str, str] = {}
    added: list[str] = []
    for f, h in zip(used, hp):
        home = palm_world + h
        spec.worldbody.add_site(name=f"home_{f.name}", pos=home.tolist(), size=[0.002, 0, 0], group=4)
    finger_channels: list[Channel] = []
    for f in used:
        lim = f.max_force if f.max_force is not None else gains.default_tip_force_limit
        for axis in ("x", "y", "z"):
            finger_channels.append(Channel(f"tip_{f.name}_{axis}", axis, f.name, gains.tip_kp, gains.tip_kv,
                                           gains.tip_force_damping, f"{PREFIX}tip_{f.name}", False))
    channels += finger_channels
    for ch in channels:  # position actuators, then motors (two contiguous ctrl blocks)
        if ch.finger is None:
            act = spec.add_actuator(name=f"{ch.joint}_p", target=ch.target, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        else:
            act = spec.add_actuator(name=f"{ch.joint}_p", target=ch.target, trntype=mujoco.mjtTrn.mjTRN_SITE,
                                    refsite=f"home_{ch.finger}", gear=list(_UNIT[AXIS_INDEX[ch.axis]]) + [0, 0, 0])
        act.set_to_position(kp=ch.kp, kv=ch.kv)
    for ch in channels:
        if ch.finger is None:
            act = spec.add_actuator(name=f"{ch.joint}_f", target=ch.target, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        else:
            act = spec.add_actuator(name=f"{ch.joint}_f", target=ch.target, trntype=mujoco.mjtTrn.mjTRN_SITE,
                                    refsite=f"home_{ch.finger}", gear=list(_UNIT[AXIS_INDEX[ch.axis]]) + [0, 0, 0])
        act.set_to_motor()
    fingers_out = []
    for f in used:
        m = mf[f.hand_finger]
        for j in m.joints:
            act = spec.add_actuator(name=f"bias_{jname[j]}", target=PREFIX + jname[j], trntype=mujoco.mjtTrn.mjTRN_JOINT)
            act.set_to_motor()
        fingers_out.append(FingerModel(f.name, f.hand_finger, tuple(PREFIX + jname[j] for j in m.joints),
                                       PREFIX + child.body(m.tip_body).name, tip_geoms[f.name], f"{PREFIX}tip_{f.name}",
                                       radii[f.name], tuple(limits.get(j, DEFAULT_TORQUE_LIMIT) for j in m.joints),
                                       tuple((cdata.xmat[m.tip_body].reshape(3, 3).T @ axes[f.name]).tolist()),
                                       f.tip_axis if PAD_CENTRE and f.tip == "capsule" else None))
        if tip_sensors:
            tip_sensors_d[f.name] = _contact_sensor(spec, tip_geoms[f.name])
            added.append(tip_sensors_d[f.name])
    for f in used:  # the model's joint damping, compensated in part (a force on the velocity)
        for j in mf[f.hand_finger].joints:
            damping = float(child.dof_damping[child.jnt_dofadr[j]])
            if damping > 0 and DAMPING_COMPENSATION > 0:
                act = spec.add_actuator(name=f"damp_{jname[j]}", target=PREFIX + jname[j],
                                        trntype=mujoco.mjtTrn.mjTRN_JOINT)
                act.set_to_velocity(kv=-DAMPING_COMPENSATION * damping)  # ctrl 0: + c D qdot
    park = {PREFIX + jname[j]: a for j, a in park_ids.items()}
    return ArticulatedLayout(
        palm_body="palm", channels=tuple(channels), tip_geoms=tip_geoms, tip_sensors=tip_sensors_d,
        tip_bodies={f.task: f.tip_body for f in fingers_out}, model_path=str(model_path), fingers=tuple(fingers_out),
        mount_quat=tuple(_mat2quat(r)), hand_joints=tuple(PREFIX + jname[j] for j in hinge), park=park,
        nominal={PREFIX + jname[j]: nominal[j] for j in used_joints}, added_sensors=tuple(added),
        hand_bodies=tuple(PREFIX + child.body(b).name for b in range(1, child.nbody)), coupled=tuple(coupled),
        homes={f.name: tuple(float(v) for v in h) for f, h in zip(used, hp)}, own_sensors=own,
        plane=plane if normal is not None else None)
