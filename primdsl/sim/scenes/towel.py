"""The towel-stack scene of Nagata & Yamanobe: pick the top towel off a stack of folded towels.

Each towel is a free slab and a hinged flap whose folds make the concavo-convex back face
(task face 3) that Search strokes. The verdict reads only the physics. docs/models.md
("The towel stack") describes the model, its options, the task frame and what is tracked.
"""
from __future__ import annotations

import math
from dataclasses import field
from typing import ClassVar, Sequence

import mujoco
import numpy as np

from primdsl.records import record
from primdsl.sim.rig import RigGains
from primdsl.sim.scene import Axis, SimFinger, SimHand, Verdict

SETTLE_TIME = 0.2  # s of physics in `bind` before the reference state is taken
TRACK_EVERY = 25  # physics steps between two displacement checks (25 ms: 5 mm in it is 0.2 m/s)
LIFT_SUCCESS = 0.050  # m the top towel's centre of mass must rise
LOWER_TOLERANCE = 0.005  # m any lower towel body may move
SLIP_DROP = 0.020  # m below its highest: the lifted towel is being lost
NOMINAL_ORIGIN = np.array([0.0, 0.0, 0.15])  # world position of the nominal task frame
PALM_HOME = (-0.04, 0.0, 0.10)  # task frame
#: friction-to-normal impedance ratio: 100 keeps the stack from creeping under the sustained
#: pushes of Search and Insert (0.6 N for 5 s: 3.6 mm of creep at 10, 0.6 mm at 100)
IMPRATIO = 100.0
_TOWEL_SOLREF = [0.01, 1.0]
_TOWEL_SOLIMP = [0.9, 0.95, 0.002, 0.5, 2.0]
# dry friction of a light flap is a soft constraint: stiff solref/solimp keep it from creeping
_HINGE_SOLREF = (0.002, 1.0)
_HINGE_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)
_Y_CAPSULE = [math.sqrt(0.5), math.sqrt(0.5), 0.0, 0.0]  # capsule local z -> world y

# randomisation ranges (see sample_towel_params); tests check samples stay inside them
RANGES = {
    "n_towels": (3, 6),
    "thickness": (0.010, 0.016),
    "mass": (0.040, 0.100),
    "friction": (0.6, 1.0),
    "dx": (-0.010, 0.010),
    "dz": (-0.005, 0.005),
    "hinge_stiffness": (0.005, 0.1),
    "flap_length": (0.045, 0.060),
    "fold_friction": (0.3, 0.6),
    "sensor_noise": (0.005, 0.015),
}


@record(kw_only=False)
class TowelParams:
    """One towel stack. Lengths in m, masses in kg, stiffness in N m/rad, noise in N."""

    seed: int
    n_towels: int
    thicknesses: tuple[float, ...]  # bottom to top
    mass: float  # per towel
    friction: float  # towel-towel and towel-table
    dx: float  # true back edge minus nominal, x
    dz: float  # true stack top minus nominal, z
    hinge_stiffness: float
    flap_length: float  # hinge line to back edge
    fold_friction: float  # N at the fold: the hinge's dry friction (cloth's internal friction)
    sensor_noise: float  # fingertip force noise std the backend should use
    depth: float = 0.18
    width: float = 0.20
    hinge_damping: float = 0.002
    hinge_range: tuple[float, float] = (-0.3, 2.2)

    @property
    def height(self) -> float:
        return float(sum(self.thicknesses))


def sample_towel_params(seed: int) -> TowelParams:
    """A random stack within `RANGES`: per stack a base thickness, per towel a +-0.5 mm jitter."""
    rng = np.random.default_rng(seed)
    u = lambda key: float(rng.uniform(*RANGES[key]))  # noqa: E731
    n = int(rng.integers(RANGES["n_towels"][0], RANGES["n_towels"][1] + 1))
    lo, hi = RANGES["thickness"]
    base = float(rng.uniform(lo + 0.0005, hi - 0.0005))
    thick = tuple(float(base + rng.uniform(-0.0005, 0.0005)) for _ in range(n))
    ks = RANGES["hinge_stiffness"]
    return TowelParams(
        seed=seed, n_towels=n, thicknesses=thick, mass=u("mass"), friction=u("friction"),
        dx=u("dx"), dz=u("dz"),
        hinge_stiffness=float(math.exp(rng.uniform(math.log(ks[0]), math.log(ks[1])))),
        flap_length=u("flap_length"), fold_friction=u("fold_friction"),
        sensor_noise=u("sensor_noise"),
    )


def _box_inertia(mass: float, half: Sequence[float]) -> list[float]:
    a, b, c = (2 * h for h in half)
    return [mass / 12 * (b * b + c * c), mass / 12 * (a * a + c * c), mass / 12 * (a * a + b * b)]


@record(frozen=False, kw_only=False)
class TowelScene:
    """The towel stack on a table; implements `primdsl.sim.scene.Scene`."""

    params: TowelParams
    timestep: float = 0.001
    name: str = "towel"
    _ref: dict = field(default_factory=dict, init=False, repr=False)
    #: the fingertips' contact here: soft and overdamped (solref 0.02 s, damping ratio 2).
    #: The rig's stiffer tips (0.004 s, ratio 1) bounce off the back side during the Search
    #: stroke, the contact opening for a tick about every 8 ms (bench/tip_contact.py counts it)
    rig_gains: ClassVar[RigGains] = RigGains(tip_solref=(0.02, 2.0))

    @property
    def sensor_noise(self) -> float:
        return self.params.sensor_noise

    # ------------------------------------------------------------------ build
    def build(self, spec: mujoco.MjSpec) -> None:
        p = self.params
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.impratio = IMPRATIO
        spec.option.jacobian = mujoco.mjtJacobian.mjJAC_SPARSE
        # sleeping islands: the stack is skipped while no finger touches it (the approach,
        # the lower towels after the lift); the hand never sleeps (it has actuators), and a
        # touch wakes the island at once (about 30 % less mj_step time per episode)
        spec.option.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
        o = NOMINAL_ORIGIN
        back_x = o[0] + p.dx
        table_z = o[2] + p.dz - p.height
        fr = [p.friction, 0.005, 0.0001]
        spec.worldbody.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_PLANE,
                                size=[0.4, 0.4, 0.01], pos=[back_x + 0.05, 0.0, table_z],
                                friction=fr, rgba=[0.55, 0.45, 0.35, 1.0])
        z = table_z
        fl, W = p.flap_length, p.width
        for k, H in enumerate(p.thicknesses):
            ls = p.depth - fl
            m_slab, m_flap = p.mass * ls / p.depth, p.mass * fl / p.depth
            colour = [0.35 + 0.1 * (k % 2), 0.55, 0.85 - 0.08 * k, 1.0]
            slab = spec.worldbody.add_body(
                name=f"towel{k}", pos=[back_x + fl, 0.0, z + H], explicitinertial=True,
                mass=m_slab, ipos=[ls / 2, 0.0, -H / 2],
                inertia=_box_inertia(m_slab, (ls / 2, W / 2, H / 2)))
            slab.add_freejoint(name=f"towel{k}_free")
            slab.add_geom(name=f"towel{k}_slab", type=mujoco.mjtGeom.mjGEOM_BOX,
                          size=[ls / 2, W / 2, H / 2], pos=[ls / 2, 0.0, -H / 2], friction=fr,
                          solref=_TOWEL_SOLREF, solimp=_TOWEL_SOLIMP, density=0.0, rgba=colour)
            flap = slab.add_body(
                name=f"towel{k}_flap", pos=[0.0, 0.0, 0.0], explicitinertial=True,
                mass=m_flap, ipos=[-fl / 2, 0.0, -H / 2],
                inertia=_box_inertia(m_flap, (fl / 2, W / 2, H / 2)))
            flap.add_joint(name=f"towel{k}_hinge", type=mujoco.mjtJoint.mjJNT_HINGE,
                           axis=[0.0, 1.0, 0.0], range=list(p.hinge_range),
                           limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                           stiffness=p.hinge_stiffness, damping=p.hinge_damping, armature=1e-6,
                           frictionloss=p.fold_friction * fl,
                           solref_friction=list(_HINGE_SOLREF), solimp_friction=list(_HINGE_SOLIMP))
            bl = fl - 0.75 * H  # flap box length: stops a quarter H short of the fold
            flap.add_geom(name=f"towel{k}_flapbox", type=mujoco.mjtGeom.mjGEOM_BOX,
                          size=[bl / 2, W / 2, H / 2], pos=[-bl / 2, 0.0, -H / 2], friction=fr,
                          contype=2, conaffinity=0,  # touched by fingertips only
                          solref=_TOWEL_SOLREF, solimp=_TOWEL_SOLIMP, density=0.0, rgba=colour)
            flap.add_geom(name=f"towel{k}_fold", type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                          size=[H / 2, W / 2, 0.0], pos=[-fl + H / 2, 0.0, -H / 2],
                          quat=_Y_CAPSULE, friction=fr, solref=_TOWEL_SOLREF,
                          solimp=_TOWEL_SOLIMP, density=0.0, rgba=colour)
            z += H

    def nominal_frame(self) -> np.ndarray:
        return NOMINAL_ORIGIN.copy()

    def palm_home(self) -> tuple[float, float, float]:
        return PALM_HOME

    # ------------------------------------------------------------- lifecycle
    def bind(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        n = self.params.n_towels
        self._slab_ids = np.array([model.body(f"towel{k}").id for k in range(n)])
        self._flap_ids = np.array([model.body(f"towel{k}_flap").id for k in range(n)])
        self._lower_ids = np.concatenate([self._slab_ids[:-1], self._flap_ids[:-1]])
        self._top_ids = np.array([self._slab_ids[-1], self._flap_ids[-1]])
        m_top = model.body_mass[self._top_ids]
        self._top_w = m_top / m_top.sum()
        self._top_geoms = {g for g in range(model.ngeom) if model.geom_bodyid[g] in set(self._top_ids)}
        self._tip_geoms = {g for g in range(model.ngeom)
                           if (model.geom(g).name or "").startswith("tip_")}
        self._fold_ids = np.array([model.geom(f"towel{k}_fold").id for k in range(n)])
        self._radius = np.array(self.params.thicknesses) / 2
        for _ in range(int(round(SETTLE_TIME / model.opt.timestep))):
            mujoco.mj_step(model, data)
        mujoco.mj_forward(model, data)
        self._ref = {
            "lower": data.xipos[self._lower_ids].copy(),
            "top_com": float(self._top_w @ data.xipos[self._top_ids, 2]),
            "fold": data.geom_xpos[self._fold_ids].copy(),
            "top_slab": data.xpos[self._slab_ids[-1]].copy(),
        }
        lo, hi = int(self._lower_ids.min()), int(self._lower_ids.max()) + 1
        if hi - lo != len(self._lower_ids):
            raise AssertionError("lower towel bodies are not contiguous")
        order = np.argsort(self._lower_ids)
        self._lower_view = data.xipos[lo:hi]  # live view, bodies in id order
        self._ref_lower = self._ref["lower"][order]
        self._buf = np.zeros_like(self._ref_lower)
        t0, t1 = int(self._top_ids.min()), int(self._top_ids.max()) + 1
        self._top_view = data.xipos[t0:t1, 2]
        self._top_wv = self._top_w[np.argsort(self._top_ids)]
        self._count = 0
        self.lower_moved_max = 0.0
        self.top_rise_max = 0.0
        #: physics times (data.time) of what the verdict reports: a lower towel first
        #: `LOWER_TOLERANCE` off its place, the lifted towel first `SLIP_DROP` below its
        #: highest (None: it did not happen); the tracking's resolution is TRACK_EVERY steps
        self.moved_at: float | None = None
        self.lost_at: float | None = None
        self.peak_at: float | None = None  # when the top towel was highest

    def before_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        pass

    def after_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        self._count += 1
        if self._count % TRACK_EVERY:
            return
        self._track(data)

    def _track(self, data: mujoco.MjData) -> None:
        buf = self._buf
        np.subtract(self._lower_view, self._ref_lower, out=buf)
        np.multiply(buf, buf, out=buf)
        moved = float(buf.sum(axis=1).max())
        if moved > self.lower_moved_max ** 2:
            self.lower_moved_max = math.sqrt(moved)
            if self.moved_at is None and self.lower_moved_max >= LOWER_TOLERANCE:
                self.moved_at = float(data.time)
        rise = float(self._top_wv @ self._top_view) - self._ref["top_com"]
        if rise > self.top_rise_max:
            self.top_rise_max = rise
            self.peak_at = float(data.time)
            self.lost_at = None
        elif self.lost_at is None and self.top_rise_max >= SLIP_DROP and rise < self.top_rise_max - SLIP_DROP:
            self.lost_at = float(data.time)

    # ------------------------------------------------------------ measures
    def top_rise(self, data: mujoco.MjData) -> float:
        """Rise of the top towel's centre of mass since the reference state, m."""
        return float(self._top_w @ data.xipos[self._top_ids, 2]) - self._ref["top_com"]

    def top_shift(self, data: mujoco.MjData) -> float:
        """How far the top towel's slab has moved along x since the reference state, m
        (positive: pushed into the stack, as an insertion that does not go under it)."""
        return float(data.xpos[self._slab_ids[-1], 0] - self._ref["top_slab"][0])

    def truth(self) -> dict[str, object]:
        """Ground truth in the nominal task frame, from the settled reference state: the
        back edge x, the stack top z and the gap heights (where two folds touch, bottom to
        top; the last is the top towel's gap). For tests and fixtures, never for control."""
        fold = self._ref["fold"] - NOMINAL_ORIGIN
        r = self._radius
        gaps = [float((fold[k - 1, 2] + r[k - 1] + fold[k, 2] - r[k]) / 2)
                for k in range(1, len(r))]
        return {"back_x": float(np.min(fold[:, 0] - r)), "top_z": float(fold[-1, 2] + r[-1]),
                "gaps_z": gaps, "top_gap_z": gaps[-1]}

    def held(self, model: mujoco.MjModel, data: mujoco.MjData) -> bool:
        """Whether a fingertip touches the top towel now."""
        for c in data.contact[: data.ncon] if data.ncon else ():
            g1, g2 = int(c.geom1), int(c.geom2)
            if (g1 in self._tip_geoms and g2 in self._top_geoms) or \
               (g2 in self._tip_geoms and g1 in self._top_geoms):
                return True
        return False

    def verdict(self, model: mujoco.MjModel, data: mujoco.MjData) -> Verdict:
        """Success: top towel's centre of mass >= `LIFT_SUCCESS` above its reference, a
        fingertip touches it, and every lower towel body stayed within `LOWER_TOLERANCE`
        over the whole trial. Failure classes, first that applies: ``lower_towels_moved``,
        ``not_lifted`` (never rose 20 mm), ``slipped_on_lift`` (rose, but is now below the
        success height or touched by no finger)."""
        self._track(data)
        rise = self.top_rise(data)
        held = self.held(model, data)
        measures = {"top_rise": rise, "top_rise_max": self.top_rise_max,
                    "lower_moved_max": self.lower_moved_max, "held": float(held),
                    "n_towels": float(self.params.n_towels)}
        if self.lower_moved_max >= LOWER_TOLERANCE:
            return Verdict(False, "lower_towels_moved", measures,
                           f"a lower towel moved {self.lower_moved_max * 1e3:.1f} mm")
        if rise >= LIFT_SUCCESS and held:
            return Verdict(True, None, measures, f"top towel lifted {rise * 1e3:.0f} mm")
        if self.top_rise_max < SLIP_DROP:
            return Verdict(False, "not_lifted", measures,
                           f"top towel rose at most {self.top_rise_max * 1e3:.1f} mm")
        return Verdict(False, "slipped_on_lift", measures,
                       f"top towel rose {self.top_rise_max * 1e3:.0f} mm, now {rise * 1e3:.0f} mm"
                       f"{'' if held else ', no finger touches it'}")


# --------------------------------------------------------------------- hands
@record(kw_only=False)
class FingerMap:
    """A task finger as a hand profile realises it."""

    task: str  # task finger name (f1, f2)
    hand_finger: str  # profile finger name
    axes: tuple[Axis, ...]  # () = fixed to the palm
    force_sensing: bool = True
    max_force: float | None = None


#: tip shape, radius (m) and friction per task finger (towel notes: f1 8 mm / 1.0, f2 4 mm / 0.3)
TOWEL_TIPS = {"f1": (0.008, 1.0), "f2": (0.004, 0.3)}
_OTHER_TIP = (0.006, 0.8)


def towel_hand(name: str, fingers: Sequence[FingerMap], homes: dict[str, tuple[float, float, float]],
               unused: dict[str, tuple[float, float, float]] | None = None,
               arm_axes: tuple[Axis, ...] = ("x", "y", "z"), travel: float = 0.2) -> SimHand:
    """A `SimHand` for the towel scene: task fingers get the scene's tips, `homes` maps a
    hand finger to its offset from the palm (task frame); `unused` hand fingers (name ->
    home) are built with a 6 mm tip and parked."""
    out = []
    for fm in fingers:
        radius, mu = TOWEL_TIPS.get(fm.task, _OTHER_TIP)
        out.append(SimFinger(fm.task, fm.hand_finger, tuple(fm.axes), homes[fm.hand_finger],
                             fm.force_sensing, "sphere", (radius,), friction=mu,
                             max_force=fm.max_force, travel=travel))
    for hf, home in (unused or {}).items():
        out.append(SimFinger(hf, hf, ("x", "y", "z"), home, False, "sphere", (_OTHER_TIP[0],),
                             friction=_OTHER_TIP[1], travel=travel, used=False))
    return SimHand(name, tuple(out), arm_axes, PALM_HOME)


def fig6_minimal_hand() -> SimHand:
    """Fig. 6 of the paper: f1 fixed to the palm with a force sensor, f2 with 2 DOF in x-z."""
    return towel_hand("fig6_minimal",
                      [FingerMap("f1", "fixed", ()), FingerMap("f2", "planar", ("x", "z"))],
                      {"fixed": (0.0, 0.0, -0.05), "planar": (-0.04, 0.0, -0.08)})


def yaskawa_4f_hand(f1: str = "F0", f2: str = "F2") -> SimHand:
    """The paper's four-fingered hand: fingers F0..F3 on a circle (radius 30 mm, F0 in +x,
    F1 in +y, ...), x/y/z each; task fingers f1, f2 mapped to two of them, the others parked."""
    ring = {f"F{k}": (0.03 * math.cos(k * math.pi / 2), 0.03 * math.sin(k * math.pi / 2), -0.06)
            for k in range(4)}
    ring = {k: tuple(round(v, 12) for v in p) for k, p in ring.items()}
    used = [FingerMap("f1", f1, ("x", "y", "z")), FingerMap("f2", f2, ("x", "y", "z"))]
    unused = {k: p for k, p in ring.items() if k not in (f1, f2)}
    return towel_hand("yaskawa_4f", used, ring, unused)
