"""The child-proof bottle scene (Michelman & Allen, Section 3): press, turn, pull, lift.

A bottle in a laterally compliant holder; its cap on a slide and a hinge whose stage
(locked, unlocked, threaded, free) is switched from the cap's own physics in `after_step`.
The verdict reads only the physics. docs/models.md ("The child-proof bottle") describes the
mechanism, its constants and the task frame.
"""
from __future__ import annotations

import enum
import math
from dataclasses import field

import mujoco
import numpy as np

from primdsl.records import record
from primdsl.sim.scene import SimFinger, SimHand, Verdict

# --- fixed geometry (metres, kilograms) -----------------------------------------------
CAP_HEIGHT = 0.015
CAP_MASS = 0.010
BOTTLE_HEIGHT = 0.080
BOTTLE_RADIUS_RATIO = 0.95  # bottle neck radius / cap radius
TABLE_HALF = (0.15, 0.15, 0.02)
BOTTLE_MASS = 0.10

# --- the bottle's holder: laterally compliant, so that a grasp force applied by one
# finger reaches the opposing, position-held finger (the principle of the fixed surface
# needs an object that can move in the grasp direction)
MOUNT_STIFFNESS = 300.0  # N/m, x and y
MOUNT_DAMPING = 5.0  # N s/m
MOUNT_ARMATURE = 0.1  # kg
MOUNT_TRAVEL = 0.006  # m either side

# --- the lock ------------------------------------------------------------------------
SPRING_STIFFNESS = 1000.0  # N/m on cap_lift while locked/unlocked
PRESS_DEPTH = 0.002  # m the cap must go down to disengage the lugs
PRESS_TRAVEL = 0.003  # m to the hard stop below the seated position
RELOCK_HYSTERESIS = 0.0005  # m
LUG_ANGLE = 1.2  # rad turned while unlocked (absolute cap_turn) to reach the thread

# --- constraint softness -------------------------------------------------------------
SLIDE_ARMATURE = 0.2  # kg, on cap_lift until free
FREE_ARMATURE = 0.01  # kg, once free: a dropped cap falls at about g/2, not g/20
HINGE_ARMATURE = 2e-4  # kg m^2 (the cap's own inertia is ~1e-6)
LOCK_DAMPING = 20.0  # N s/m on cap_lift while sprung (about 0.7 of critical)
FREE_DAMPING = 0.5  # N s/m on cap_lift in the thread and free
TURN_LIMIT = 1000.0  # rad, a stop nobody reaches
_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)  # joint limits of the cap
# The thread couples a 0.2 kg slide to a 2e-4 kg m^2 hinge. MuJoCo's regulariser for a
# joint equality uses the sum of the two dofs' inverse weights (~5000, the hinge's),
# not the coupled (~5), so at impedance 0.99 a 3 N pull stretched the thread 0.4 mm;
# at 0.9999 (MuJoCo's maximum) it stretches it ~5 um.
_SOLIMP_EQ = (0.9999, 0.9999, 0.001, 0.5, 2.0)
# the cap's contacts: its geom outranks the rig's tips (priority 1), so the sampled
# friction and these contact parameters are the ones used against the pads
CAP_PRIORITY = 2
IMPRATIO = 10.0
CAP_SOLREF = (0.004, 1.0)
_SOLIMP_CONTACT = (0.95, 0.99, 0.001, 0.5, 2.0)

#: success needs the cap this far above its seated position (and held)
LIFT_SUCCESS = 0.020
#: contact normal force (N) above which a body counts as touching the cap
TOUCH_FORCE = 0.05
#: upward contact force (N) on the cap that counts as a pull (the cap weighs 0.1 N)
PULL_FORCE = 0.5
#: lift (m) off the thread after which losing the cap is a drop
DROP_LIFT = 0.002

# --- randomisation bounds (inclusive), per `sample_cap_params` -------------------------
PARAM_BOUNDS: dict[str, tuple[float, float]] = {
    "radius": (0.012, 0.020),  # m
    "unlock_force": (3.0, 5.0),  # N
    "pitch": (0.0025, 0.0045),  # m per turn
    "turns_to_free": (1.0, 3.0),  # turns in the thread after the lugs
    "friction": (0.8, 1.2),  # Coulomb coefficient pad/cap (the cap's geom wins: priority)
    "thread_torque": (0.002, 0.006),  # N m friction torque on cap_turn
    "force_noise": (0.005, 0.03),  # N, std of fingertip force readings
    "offset_xy": (-0.0015, 0.0015),  # m, true cap centre vs nominal, per axis
    "offset_z": (-0.001, 0.001),  # m
}


class CapStage(str, enum.Enum):
    """Ground truth of the cap mechanism; see the module docstring."""

    LOCKED = "locked"
    UNLOCKED = "unlocked"
    THREADED = "threaded"
    FREE = "free"


@record(kw_only=False)
class CapParams:
    """One randomised cap. SI units; see `PARAM_BOUNDS` for the ranges sampled."""

    radius: float = 0.015
    unlock_force: float = 4.0
    pitch: float = 0.0035
    turns_to_free: float = 1.5
    friction: float = 1.0
    thread_torque: float = 0.004
    force_noise: float = 0.01
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    seed: int | None = None

    @property
    def spring_preload(self) -> float:
        """Spring force (N) on the seated cap: at PRESS_DEPTH the spring carries
        `unlock_force` plus the cap's weight."""
        return self.unlock_force + CAP_MASS * 9.81 - SPRING_STIFFNESS * PRESS_DEPTH


def sample_cap_params(seed: int) -> CapParams:
    """A cap drawn uniformly within `PARAM_BOUNDS`; the same seed gives the same cap."""
    rng = np.random.default_rng([0xCA9, seed])
    u = {k: float(rng.uniform(*v)) for k, v in PARAM_BOUNDS.items() if not k.startswith("offset")}
    ox, oy = (float(v) for v in rng.uniform(*PARAM_BOUNDS["offset_xy"], size=2))
    oz = float(rng.uniform(*PARAM_BOUNDS["offset_z"]))
    return CapParams(offset=(ox, oy, oz), seed=seed, **u)


@record(frozen=False, kw_only=False)
class _History:
    """What the verdict needs to know about the past (updated every physics step)."""

    max_pull_not_free: float = 0.0  # N, largest upward contact force on the cap before free
    max_pull_free: float = 0.0  # N, same once free
    max_lift_free: float = 0.0  # m, highest the cap got above where it came free
    transitions: list[tuple[float, str]] = field(default_factory=list)


class CapScene:
    """A child-proof bottle on a table; implements `primdsl.sim.scene.Scene`."""

    name = "childproof_cap"
    #: 1 ms: the backend's default control period must be a multiple of it
    timestep = 0.001

    def __init__(self, params: CapParams | None = None) -> None:
        self.params = params if params is not None else CapParams()
        self._frame = np.array([0.0, 0.0, BOTTLE_HEIGHT + CAP_HEIGHT])  # nominal, world
        self._stage = CapStage.LOCKED
        self._hist = _History()
        self._free_angle = math.inf
        self._z_free = 0.0

    # --- Scene protocol ----------------------------------------------------------------
    def build(self, spec: mujoco.MjSpec) -> None:
        """Add table, bottle, cap (joints, lock and thread equalities, a net-force sensor)."""
        p = self.params
        ox, oy, oz = p.offset
        g = mujoco.mjtGeom
        # friction that holds: with the default pyramidal cone and impratio 1 a pad
        # pressing 3 N down on a 6 N grasp creeps down the cap side at ~20 mm/s
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.impratio = IMPRATIO
        spec.worldbody.add_geom(
            name="cap_table", type=g.mjGEOM_BOX, size=list(TABLE_HALF),
            pos=[0, 0, -TABLE_HALF[2]], rgba=[0.55, 0.45, 0.35, 1],
        )
        bottle = spec.worldbody.add_body(name="cap_bottle", pos=[ox, oy, 0.0])
        dt = self.timestep
        for ax, v in (("x", [1, 0, 0]), ("y", [0, 1, 0])):
            j = bottle.add_joint(
                name=f"cap_mount_{ax}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=v,
                stiffness=MOUNT_STIFFNESS, damping=MOUNT_DAMPING, armature=MOUNT_ARMATURE,
                range=[-MOUNT_TRAVEL, MOUNT_TRAVEL],
            )
            j.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        half = (BOTTLE_HEIGHT + oz) / 2
        bottle.add_geom(
            name="cap_bottle_geom", type=g.mjGEOM_CYLINDER,
            size=[BOTTLE_RADIUS_RATIO * p.radius, half, 0], pos=[0, 0, half],
            mass=BOTTLE_MASS, rgba=[0.9, 0.6, 0.2, 0.8],
        )
        cap = bottle.add_body(name="cap", pos=[0, 0, BOTTLE_HEIGHT + oz])
        lift = cap.add_joint(
            name="cap_lift", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1],
            range=[-PRESS_TRAVEL, 0.0], stiffness=SPRING_STIFFNESS,
            springref=p.spring_preload / SPRING_STIFFNESS, damping=LOCK_DAMPING,
            armature=SLIDE_ARMATURE,
        )
        lift.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        lift.solref_limit = [2 * dt, 1.0]
        lift.solimp_limit = list(_SOLIMP)
        turn = cap.add_joint(
            name="cap_turn", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1],
            range=[0.0, TURN_LIMIT], frictionloss=p.thread_torque, armature=HINGE_ARMATURE,
            damping=1e-4,
        )
        turn.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        turn.solref_limit = [2 * dt, 1.0]
        turn.solimp_limit = list(_SOLIMP)
        turn.solref_friction = [2 * dt, 1.0]
        cap.add_geom(
            name="cap_geom", type=g.mjGEOM_CYLINDER, size=[p.radius, CAP_HEIGHT / 2, 0],
            pos=[0, 0, CAP_HEIGHT / 2], mass=CAP_MASS, priority=CAP_PRIORITY,
            friction=[p.friction, 0.005, 0.0001], solref=list(CAP_SOLREF),
            solimp=list(_SOLIMP_CONTACT), rgba=[0.95, 0.95, 0.95, 1],
        )
        spec.add_exclude(bodyname1="cap_bottle", bodyname2="cap")
        spec.add_exclude(bodyname1="world", bodyname2="cap_bottle")
        eq = mujoco.mjtEq.mjEQ_JOINT
        lock = spec.add_equality(name="cap_lock", type=eq, name1="cap_turn", active=True)
        thread = spec.add_equality(
            name="cap_thread", type=eq, name1="cap_lift", name2="cap_turn", active=False
        )
        for e in (lock, thread):
            e.objtype = mujoco.mjtObj.mjOBJ_JOINT
            e.solref = [2 * dt, 1.0]
            e.solimp = list(_SOLIMP_EQ)
        lock.data[:5] = [0.0, 0, 0, 0, 0]
        thread.data[:5] = [0.0, p.pitch / (2 * math.pi), 0, 0, 0]
        spec.add_sensor(
            name="cap_netforce", type=mujoco.mjtSensor.mjSENS_CONTACT,
            objtype=mujoco.mjtObj.mjOBJ_GEOM, objname="cap_geom", intprm=[3, 3, 1],
        )

    def nominal_frame(self) -> np.ndarray:
        """World position of the nominal task-frame origin (the nominal cap top centre)."""
        return self._frame.copy()

    def palm_home(self) -> tuple[float, float, float]:
        return (0.0, 0.0, PALM_HEIGHT)

    def bind(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Look up ids; put the mechanism in ``locked`` at the current (seated) pose."""
        self._j_lift = model.joint("cap_lift").id
        self._j_turn = model.joint("cap_turn").id
        self._q_lift = int(model.jnt_qposadr[self._j_lift])
        self._q_turn = int(model.jnt_qposadr[self._j_turn])
        self._d_lift = int(model.jnt_dofadr[self._j_lift])
        self._eq_lock = model.equality("cap_lock").id
        self._eq_thread = model.equality("cap_thread").id
        self._geom = model.geom("cap_geom").id
        self._s_adr = int(model.sensor("cap_netforce").adr[0])
        self._scene_bodies = {0, model.body("cap").id, model.body("cap_bottle").id}
        self._hist = _History()
        self._free_angle = math.inf
        self._z_free = 0.0
        self._enter(CapStage.LOCKED, model, data)
        self._hist.transitions.clear()

    def before_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Nothing: the mechanism reacts to the state a step produced, in `after_step`."""

    def after_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Advance the mechanism from the cap's joint positions; keep the verdict's history."""
        z = float(data.qpos[self._q_lift])
        th = float(data.qpos[self._q_turn])
        st = self._stage
        if st is CapStage.LOCKED:
            if z < -PRESS_DEPTH:
                self._enter(CapStage.UNLOCKED, model, data)
        elif st is CapStage.UNLOCKED:
            if th >= LUG_ANGLE:
                self._enter(CapStage.THREADED, model, data)
            elif z > -PRESS_DEPTH + RELOCK_HYSTERESIS:
                self._enter(CapStage.LOCKED, model, data)
        elif st is CapStage.THREADED:
            if th >= self._free_angle:
                self._enter(CapStage.FREE, model, data)
        pull = -float(data.sensordata[self._s_adr + 3])  # contact force ON the cap, world z
        h = self._hist
        if self._stage is CapStage.FREE:
            h.max_pull_free = max(h.max_pull_free, pull)
            h.max_lift_free = max(h.max_lift_free, z - self._z_free)
        else:
            h.max_pull_not_free = max(h.max_pull_not_free, pull)

    def verdict(self, model: mujoco.MjModel, data: mujoco.MjData) -> Verdict:
        """success: free, >= `LIFT_SUCCESS` above seated, and pressed from opposite sides
        by two bodies not of this scene (the pads). Otherwise, from the physics:

        * ``still_threaded``: not free, and the cap was pulled up (> `PULL_FORCE` on it)
          or turned into the thread;
        * ``not_lifted``: not free and never pulled nor threaded; or free and held but
          lower than `LIFT_SUCCESS`; or free, not held and never pulled;
        * ``dropped``: free, not held, after it had been lifted >= `DROP_LIFT` off the
          thread;
        * ``slipped``: free, not held, pulled but never lifted that far.
        """
        z = self.cap_height(data)
        held, n_touch = self._held(model, data)
        h = self._hist
        m = {
            "cap_height": z,
            "cap_turns": self.cap_angle(data) / (2 * math.pi),
            "touching_bodies": float(n_touch),
            "max_pull_not_free": h.max_pull_not_free,
            "max_pull_free": h.max_pull_free,
            "max_lift_free": h.max_lift_free,
        }
        st = self._stage
        where = f"{1000 * z:.1f} mm above seated, {n_touch} bodies touching"
        if st is CapStage.FREE and held and z >= LIFT_SUCCESS:
            return Verdict(True, None, m, f"cap off and held, {where}")
        if st is not CapStage.FREE:
            pulled = h.max_pull_not_free > PULL_FORCE or st is CapStage.THREADED
            kind = "still_threaded" if pulled else "not_lifted"
            return Verdict(False, kind, m, f"cap {st.value}, {where}")
        if held:
            return Verdict(False, "not_lifted", m, f"free and held but low, {where}")
        if h.max_lift_free >= DROP_LIFT:
            kind = "dropped"
        elif h.max_pull_free > PULL_FORCE:
            kind = "slipped"
        else:
            kind = "not_lifted"
        return Verdict(False, kind, m, f"free, not held, {where}")

    def set_stage(self, model: mujoco.MjModel, data: mujoco.MjData, stage: CapStage) -> None:
        """Put the mechanism in `stage` at the cap's current pose, as `after_step` would on
        that transition (for constructed states in tests; a trial never calls it)."""
        self._enter(CapStage(stage), model, data)

    @property
    def sensor_noise(self) -> float:
        """Std (N) of the fingertip force noise; `MujocoBackend` reads it."""
        return self.params.force_noise

    # --- ground truth, for tests and verdicts only -------------------------------------
    @property
    def stage(self) -> CapStage:
        """The mechanism's stage now (ground truth; never for the controller)."""
        return self._stage

    def is_free(self) -> bool:
        return self._stage is CapStage.FREE

    def cap_height(self, data: mujoco.MjData) -> float:
        """Cap height above its seated position, m (negative while pressed down)."""
        return float(data.qpos[self._q_lift])

    def cap_angle(self, data: mujoco.MjData) -> float:
        """Cap turn, rad, counter-clockwise seen from above (unscrewing) positive."""
        return float(data.qpos[self._q_turn])

    def true_frame(self) -> np.ndarray:
        """World position of the true cap top centre."""
        return self._frame + np.asarray(self.params.offset)

    def turns_to_free(self, data: mujoco.MjData) -> float:
        """Turns the cap still has to make in the thread before it is free (inf before the
        thread, 0 once free)."""
        if self._stage is CapStage.FREE:
            return 0.0
        return max(0.0, (self._free_angle - self.cap_angle(data)) / (2 * math.pi))

    @property
    def transitions(self) -> list[tuple[float, str]]:
        """(sim time, stage entered), in order."""
        return list(self._hist.transitions)

    # --- internals ----------------------------------------------------------------------
    def _enter(self, stage: CapStage, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Switch constraints, stops, spring and damping to `stage` at the current pose."""
        z = float(data.qpos[self._q_lift])
        th = float(data.qpos[self._q_turn])
        p = self.params
        jl, jt = self._j_lift, self._j_turn
        lock = thread = 0
        if stage in (CapStage.LOCKED, CapStage.UNLOCKED):
            lock = int(stage is CapStage.LOCKED)
            model.eq_data[self._eq_lock, 0] = th
            model.jnt_stiffness[jl] = SPRING_STIFFNESS
            model.dof_damping[self._d_lift] = LOCK_DAMPING
            model.dof_armature[self._d_lift] = SLIDE_ARMATURE
            model.jnt_range[jl] = (-PRESS_TRAVEL, 0.0)
            model.jnt_range[jt] = (0.0, TURN_LIMIT)
        elif stage is CapStage.THREADED:
            thread = 1
            c1 = p.pitch / (2 * math.pi)
            model.eq_data[self._eq_thread, 0] = z - c1 * th
            model.eq_data[self._eq_thread, 1] = c1
            model.jnt_stiffness[jl] = 0.0
            model.dof_damping[self._d_lift] = FREE_DAMPING
            model.jnt_range[jl] = (-PRESS_TRAVEL, 1.0)
            model.dof_armature[self._d_lift] = SLIDE_ARMATURE
            model.jnt_range[jt] = (th, TURN_LIMIT)
            self._free_angle = th + 2 * math.pi * p.turns_to_free
        else:
            model.jnt_stiffness[jl] = 0.0
            model.dof_damping[self._d_lift] = FREE_DAMPING
            model.dof_armature[self._d_lift] = FREE_ARMATURE
            model.jnt_range[jl] = (z, z + 1.0)
            model.jnt_range[jt] = (-TURN_LIMIT, TURN_LIMIT)
            self._z_free = z
        data.eq_active[self._eq_lock] = lock
        data.eq_active[self._eq_thread] = thread
        self._stage = stage
        self._hist.transitions.append((float(data.time), stage.value))

    def _held(self, model: mujoco.MjModel, data: mujoco.MjData) -> tuple[bool, int]:
        """Whether two bodies not of the scene press the cap from opposite sides."""
        centre = data.xpos[model.geom_bodyid[self._geom]]
        dirs: dict[int, np.ndarray] = {}
        f6 = np.zeros(6)
        for i in range(data.ncon):
            c = data.contact[i]
            if self._geom not in (c.geom1, c.geom2):
                continue
            other = c.geom2 if c.geom1 == self._geom else c.geom1
            body = int(model.geom_bodyid[other])
            if body in self._scene_bodies or c.efc_address < 0:
                continue
            mujoco.mj_contactForce(model, data, i, f6)
            if f6[0] < TOUCH_FORCE:
                continue
            r = np.asarray(c.pos[:2]) - centre[:2]
            dirs[body] = dirs.get(body, np.zeros(2)) + r / (np.linalg.norm(r) + 1e-12)
        vs = list(dirs.values())
        opposite = any(float(a @ b) < 0 for i, a in enumerate(vs) for b in vs[i + 1:])
        return opposite, len(vs)


# --- the hand -------------------------------------------------------------------------
PALM_HEIGHT = 0.06  # palm origin above the nominal cap top, m
PAD_RADIUS = 0.008
PAD_HALF_LENGTH = 0.036  # m: a centred pad follows a quarter turn of the largest cap (31.4 mm)
PAD_Z = -CAP_HEIGHT / 2  # pad axis height in the task frame (mid side of the cap)
OPEN_Y = 0.034  # |y| of the pad axes at home: > 20 mm cap + 8 mm pad + 6 mm clearance
ROLL_X = 0.0  # |x| of the pad centres at home: 0, so the pads face each other across the cap


def cap_hand(
    pad_radius: float = PAD_RADIUS,
    pad_half_length: float = PAD_HALF_LENGTH,
    open_y: float = OPEN_Y,
    roll_x: float = ROLL_X,
    friction: float = 1.0,
    max_force: float | None = 20.0,
    travel: float = 0.06,
) -> SimHand:
    """A Utah/MIT-like two-finger side grasp: thumb F0 at -y, index F1 at +y.

    Each finger moves along x, y and z and senses force; its pad is a capsule along x.
    At home the pads sit either side of the cap at mid side height, open by
    ``open_y - pad_radius - radius``, facing each other (`roll_x` 0: the tip-centre
    distance is then the grasp width plus the two pad radii, which is what the task's
    ``width(F0, F1)`` measures); a pad of half-length 36 mm keeps the contact on its
    straight part through a quarter-turn log-roll (F0 +x, F1 -x, up to 31.4 mm on a
    20 mm cap). Homes are relative to the palm (`CapScene.palm_home`).
    """
    dz = PAD_Z - PALM_HEIGHT
    common = dict(
        axes=("x", "y", "z"), tip="capsule", tip_size=(pad_radius, pad_half_length),
        tip_axis="x", friction=friction, max_force=max_force, travel=travel,
    )
    f0 = SimFinger(name="F0", hand_finger="thumb", home=(-roll_x, -open_y, dz), **common)
    f1 = SimFinger(name="F1", hand_finger="index", home=(roll_x, open_y, dz), **common)
    return SimHand(name="utah_mit", fingers=(f0, f1), palm_home=(0.0, 0.0, PALM_HEIGHT))
