"""The simulated hand (the rig): a palm on a Cartesian arm and fingertips on slides, built with MjSpec.

`add_rig(spec, hand, origin, palm_home)` adds a `SimHand` (its axes come from the mapping,
`primdsl.sim.hands`) to a spec and returns a `RigLayout`, the names of what it built in the
order the backend relies on; `RigGains` holds the rig's masses, gains and contact
parameters. What it builds (bodies, joints, task-frame tendons, actuators, contact
sensors), their names and sign conventions are in docs/models.md, "The rig"; what the rig
is and is not, in docs/scenes.md.
"""
from __future__ import annotations


import mujoco
import numpy as np

from primdsl.records import record
from primdsl.sim.scene import SimFinger, SimHand
from primdsl.names import AXIS_INDEX

#: m, the activation range of a position actuator when no goal bounds its target (beyond any travel)
ACT_RANGE = 10.0
_UNIT = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}
_CAPSULE_QUAT = {  # rotate the capsule's local z onto the tip axis
    "x": (np.sqrt(0.5), 0.0, np.sqrt(0.5), 0.0),
    "y": (np.sqrt(0.5), -np.sqrt(0.5), 0.0, 0.0),
    "z": (1.0, 0.0, 0.0, 0.0),
}


@record(kw_only=False)
class RigGains:
    """Physical constants of the rig and the gains of its position (p) mode.

    `*_kp`/`*_kv` are the stiffness (N/m) and damping (N s/m) of p mode;
    `*_force_damping` is the damping kept in f mode and the floor of i-mode damping, so
    that a force-controlled axis with nothing to push against settles at
    ``force / force_damping`` m/s instead of accelerating without bound.
    """

    palm_mass: float = 1.0
    palm_kp: float = 20000.0
    palm_kv: float = 400.0
    palm_force_damping: float = 30.0
    tip_mass: float = 0.02
    tip_armature: float = 0.02
    tip_kp: float = 2000.0
    tip_kv: float = 60.0
    tip_force_damping: float = 2.0
    tip_solref: tuple[float, float] = (0.004, 1.0)
    tip_solimp: tuple[float, float, float] = (0.95, 0.99, 0.001)
    default_palm_force_limit: float = 200.0  # N, actuator force range of an arm axis
    default_tip_force_limit: float = 40.0  # N, when SimFinger.max_force is None


@record(kw_only=False)
class Channel:
    """One actuated slide joint: an arm axis (`finger` is None) or a finger axis."""

    joint: str
    axis: str
    finger: str | None  # SimFinger.name, None for the palm
    kp: float
    kv: float
    force_damping: float
    target: str = ""  # what the actuators act on: the joint, or the task-frame tendon
    tendon: bool = False


@record(kw_only=False)
class RigLayout:
    """Names of what `add_rig` built, in the order the controller relies on."""

    palm_body: str
    channels: tuple[Channel, ...]  # palm channels first, then fingers in SimHand order
    tip_geoms: dict[str, str]  # finger name -> tip geom
    tip_sensors: dict[str, str]  # finger name -> contact sensor
    tip_bodies: dict[str, str]  # finger name -> body carrying the tip geom (palm if fixed)


def _slide(body: "mujoco.MjsBody", name: str, axis: str, travel: float,
           armature: float, limit: float) -> None:
    body.add_joint(
        name=name,
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=list(_UNIT[axis]),
        range=[-travel, travel],
        limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        armature=armature,
        actfrcrange=[-limit, limit],
        actfrclimited=mujoco.mjtLimited.mjLIMITED_TRUE,
    )


def _tip_geom(body: "mujoco.MjsBody", finger: SimFinger, pos: tuple[float, float, float],
              gains: RigGains) -> str:
    name = f"tip_{finger.name}"
    kw: dict = dict(
        name=name,
        pos=list(pos),
        friction=[finger.friction, 0.005, 0.0001],
        priority=1,
        solref=list(gains.tip_solref),
        solimp=list(gains.tip_solimp) + [0.5, 2.0],
        condim=3,
        contype=3,  # bit 2: scene geoms that only fingertips touch (e.g. towel flap boxes)
        conaffinity=3,
        density=0.0,
        rgba=[0.85, 0.35, 0.2, 1.0] if finger.used else [0.5, 0.5, 0.5, 0.4],
    )
    if finger.tip == "sphere":
        kw.update(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[finger.tip_size[0], 0, 0])
    elif finger.tip == "capsule":
        radius, half = finger.tip_size[0], finger.tip_size[1]
        kw.update(type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[radius, half, 0],
                  quat=list(_CAPSULE_QUAT[finger.tip_axis]))
    else:  # pragma: no cover - SimFinger.tip is a Literal
        raise ValueError(f"unknown tip shape {finger.tip!r} of finger {finger.name}")
    body.add_geom(**kw)
    return name


def _contact_sensor(spec: mujoco.MjSpec, geom: str) -> str:
    name = f"{geom}_force"
    spec.add_sensor(
        name=name,
        type=mujoco.mjtSensor.mjSENS_CONTACT,
        objtype=mujoco.mjtObj.mjOBJ_GEOM,
        objname=geom,
        intprm=[3, 3, 1],  # data = found|force, reduce = netforce, num = 1
    )
    return name


def add_rig(spec: mujoco.MjSpec, hand: SimHand, origin: np.ndarray,
            palm_home: tuple[float, float, float], gains: RigGains = RigGains()) -> RigLayout:
    """Add `hand` to `spec` with the palm at ``origin + palm_home`` (world). See module doc.

    Call it before the scene adds its bodies, so that the palm's joints come first.
    """
    names = [f.name for f in hand.fingers]
    if len(set(names)) != len(names):
        raise ValueError(f"finger names of hand {hand.name!r} must be unique, got {names}")
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    palm = spec.worldbody.add_body(
        name="palm", pos=list(np.asarray(origin, float) + np.asarray(palm_home, float)),
        gravcomp=1.0, explicitinertial=True, mass=gains.palm_mass,
        inertia=[0.002, 0.002, 0.002],
    )
    palm.add_geom(name="palm_visual", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.02, 0.03, 0.008],
                  contype=0, conaffinity=0, density=0.0, rgba=[0.3, 0.3, 0.35, 0.5], group=2)
    channels: list[Channel] = []
    for axis in hand.arm_axes:
        joint = f"palm_{axis}"
        _slide(palm, joint, axis, travel=1.0, armature=0.0, limit=gains.default_palm_force_limit)
        channels.append(Channel(joint, axis, None, gains.palm_kp, gains.palm_kv,
                                gains.palm_force_damping))
    tip_geoms: dict[str, str] = {}
    tip_sensors: dict[str, str] = {}
    tip_bodies: dict[str, str] = {}
    for finger in hand.fingers:
        if not finger.axes:  # fixed finger: a geom on the palm
            tip_geoms[finger.name] = _tip_geom(palm, finger, finger.home, gains)
            tip_bodies[finger.name] = "palm"
        else:
            body = palm.add_body(
                name=f"tip_{finger.name}", pos=list(finger.home), gravcomp=1.0,
                explicitinertial=True, mass=gains.tip_mass, inertia=[1e-6, 1e-6, 1e-6],
            )
            limit = finger.max_force if finger.max_force is not None else gains.default_tip_force_limit
            for axis in finger.axes:
                joint = f"tip_{finger.name}_{axis}"
                _slide(body, joint, axis, finger.travel, gains.tip_armature, limit)
                channels.append(Channel(joint, axis, finger.name, gains.tip_kp, gains.tip_kv,
                                        gains.tip_force_damping))
            tip_geoms[finger.name] = _tip_geom(body, finger, (0.0, 0.0, 0.0), gains)
            tip_bodies[finger.name] = body.name
        tip_sensors[finger.name] = _contact_sensor(spec, tip_geoms[finger.name])
    used = {f.name for f in hand.fingers if f.used}
    limits = {f.name: (f.max_force if f.max_force is not None else gains.default_tip_force_limit)
              for f in hand.fingers}
    for k, ch in enumerate(channels):
        if ch.finger in used and ch.axis in hand.arm_axes:
            tendon = spec.add_tendon(name=f"{ch.joint}_w", actfrcrange=[-limits[ch.finger],
                                                                         limits[ch.finger]],
                                     actfrclimited=mujoco.mjtLimited.mjLIMITED_TRUE)
            tendon.wrap_joint(f"palm_{ch.axis}", 1.0)
            tendon.wrap_joint(ch.joint, 1.0)
            channels[k] = Channel(ch.joint, ch.axis, ch.finger, ch.kp, ch.kv, ch.force_damping,
                                  f"{ch.joint}_w", True)
        else:
            channels[k] = Channel(ch.joint, ch.axis, ch.finger, ch.kp, ch.kv, ch.force_damping,
                                  ch.joint, False)
    for ch in channels:  # position actuators, then motors (two contiguous ctrl blocks)
        trn = mujoco.mjtTrn.mjTRN_TENDON if ch.tendon else mujoco.mjtTrn.mjTRN_JOINT
        act = spec.add_actuator(name=f"{ch.joint}_p", target=ch.target, trntype=trn)
        act.set_to_position(kp=ch.kp, kv=ch.kv)
        # its target is its activation and its ctrl the target's velocity: MuJoCo moves a
        # ramp's target step by step and stops it at the goal (actrange)
        act.dyntype = mujoco.mjtDyn.mjDYN_INTEGRATOR
        act.dynprm[0] = 1.0
        act.actlimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.actrange = [-ACT_RANGE, ACT_RANGE]
    for ch in channels:
        trn = mujoco.mjtTrn.mjTRN_TENDON if ch.tendon else mujoco.mjtTrn.mjTRN_JOINT
        act = spec.add_actuator(name=f"{ch.joint}_f", target=ch.target, trntype=trn)
        act.set_to_motor()
    return RigLayout("palm", tuple(channels), tip_geoms, tip_sensors, tip_bodies)
