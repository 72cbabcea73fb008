"""A data scene in MuJoCo: the `Scene` of a scene file, and its kit for the trial runner.

`DataScene(spec, seed)` is one trial's scene of a loaded scene file (its ranges drawn from
the trial's seed): it builds the file's bodies, joints, included MJCF, lights and cameras,
and reads its verdict from the physics only. `DataKit` gives the runner what a Python
scene's kit module gives (`make_scene`, `make_hand`, `truth`, `judge`). What each does is in
docs/scenes.md, "How a scene file runs"; the file format in its "Scene file reference".
"""
from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np

from primdsl.sim.hands import HandSpec
from primdsl.sim.scene import SimFinger, SimHand, Verdict
from primdsl.sim.scenes import predicates as Pr
from primdsl.sim.scenes import spec as S

#: simulated seconds between evaluations of the predicates that remember (for, ever)
CHECK_PERIOD = 0.005
#: fingertip force limit when the profile gives none, N
DEFAULT_MAX_FORCE = 20.0
_SEED = 0x5CE7E


def _quat(euler: tuple[float, float, float]) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_euler2Quat(q, np.asarray(euler, float), "xyz")
    return q


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    out = np.zeros(3)
    mujoco.mju_rotVecQuat(out, np.asarray(v, float), q)
    return out


def _conj(q: np.ndarray) -> np.ndarray:
    return np.array([q[0], -q[1], -q[2], -q[3]])


def _mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.zeros(4)
    mujoco.mju_mulQuat(out, a, b)
    return out


class DataScene:
    """One trial's scene of a scene file (see the module docstring)."""

    #: the hooks run once a control period, after all its physics steps (what they do
    #: needs no more: the predicates that remember are advanced every `CHECK_PERIOD`)
    per_step_hooks = False

    def __init__(self, spec: S.SceneSpec, seed: int) -> None:
        self.finger_tip_geoms: dict[str, str] = {}  # the backend's, set before `bind` (else the rig's names)
        self.spec = spec
        self.name = spec.name
        self.timestep = spec.timestep
        self.sensor_noise = spec.sensor_noise
        rng = np.random.default_rng([_SEED, int(seed)])
        self.bodies: dict[str, dict[str, Any]] = {}
        for b in spec.bodies:
            self.bodies[b.name] = {
                "size": [q.draw(rng) for q in b.size], "pos": np.array([q.draw(rng) for q in b.pos]),
                "euler": [q.draw(rng) for q in b.euler], "mass": b.mass.draw(rng) if b.mass else None,
                "friction": b.friction.draw(rng),
            }
        self.joints = {j.name: {"stiffness": j.stiffness.draw(rng), "damping": j.damping.draw(rng),
                                "friction": j.friction.draw(rng), "spring_ref": j.spring_ref.draw(rng),
                                "range": [q.draw(rng) for q in j.range] if j.range else None,
                                "pos": np.array([q.draw(rng) for q in j.pos]) if j.pos else None}
                       for j in spec.joints}
        self.mjcf_pos = [np.array([q.draw(rng) for q in m.pos]) for m in spec.mjcf]
        self.palm = tuple(q.lo for q in spec.palm)
        self.origin = np.asarray(spec.origin, float)
        self._evals: list[Any] = []
        self.faults: dict[str, Any] = {}

    # --- faults (primdsl.sim.faults): pose error of the fault bodies, friction of every body
    def apply_faults(self, pose: tuple[float, float, float], friction: float) -> dict[str, Any]:
        """A fault profile's pose error shifts the fault bodies (a free body only in x and y:
        shifted in z it would start inside its support, or drop onto it); its friction
        factor scales every body's friction."""
        frees = {b.name for b in self.spec.bodies if b.free}
        for name in self.spec.fault_bodies:
            shift = np.asarray(pose, float) * (np.array([1.0, 1.0, 0.0]) if name in frees else 1.0)
            self.bodies[name]["pos"] = self.bodies[name]["pos"] + shift
        for b in self.bodies.values():
            b["friction"] *= friction
        return {"pose": [round(v, 6) for v in pose], "friction_scale": round(friction, 6),
                "bodies": list(self.spec.fault_bodies)}

    # --- Scene protocol
    def build(self, ms: mujoco.MjSpec) -> None:
        sp = self.spec
        ms.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        ms.option.impratio = 10.0
        ms.visual.headlight.ambient = [0.35, 0.35, 0.35]
        ms.visual.headlight.diffuse = [0.45, 0.45, 0.45]
        w = ms.worldbody
        lights = sp.lights or (S.LightSpec((0.3, -0.4, 0.8), _unit((-0.3, 0.4, -0.8)), 0.6),
                               S.LightSpec((-0.3, 0.3, 0.9), _unit((0.3, -0.3, -0.9)), 0.4))
        for k, li in enumerate(lights):
            w.add_light(name=f"scene_light_{k}", pos=list(li.pos), dir=list(li.dir), diffuse=[li.diffuse] * 3,
                        specular=[0.1, 0.1, 0.1], castshadow=False)
        made: dict[str, Any] = {}
        world_pose: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        pending = list(sp.bodies)
        while pending:  # parents before children
            rest = []
            for b in pending:
                if b.parent is not None and b.parent not in made:
                    rest.append(b)
                    continue
                d = self.bodies[b.name]
                p, q = d["pos"], _quat(d["euler"])
                if b.parent is None:
                    parent, wp, wq = w, p, q
                else:  # pos and euler relative to the parent
                    pp, pq = world_pose[b.parent]
                    parent, wp, wq = made[b.parent], pp + _rotate(pq, p), _mul(pq, q)
                body = parent.add_body(name=b.name, pos=list(p), quat=list(q))
                if b.free:
                    body.add_freejoint(name=f"{b.name}_free")
                self._geom(ms, body, b, d)
                made[b.name] = body
                world_pose[b.name] = (wp, wq)
            if len(rest) == len(pending):  # pragma: no cover - the loader refuses unknown parents
                raise ValueError(f"bodies with unknown parents: {[b.parent for b in rest]}")
            pending = rest
        for j in sp.joints:
            d = self.joints[j.name]
            pp, pq = world_pose[j.body]
            anchor = d["pos"] if d["pos"] is not None else pp
            kw: dict[str, Any] = dict(
                name=j.name, type=mujoco.mjtJoint.mjJNT_HINGE if j.type == "hinge" else mujoco.mjtJoint.mjJNT_SLIDE,
                axis=list(_rotate(_conj(pq), np.asarray(j.axis))), pos=list(_rotate(_conj(pq), anchor - pp)),
                stiffness=d["stiffness"], damping=d["damping"], frictionloss=d["friction"],
                springref=d["spring_ref"], armature=1e-4,
            )
            if d["range"] is not None:
                kw.update(range=list(d["range"]), limited=mujoco.mjtLimited.mjLIMITED_TRUE)
            made[j.body].add_joint(**kw)
        self._alias: dict[str, str] = {}  # a name the file uses -> the model's name
        for k, (m, pos) in enumerate(zip(sp.mjcf, self.mjcf_pos)):
            child = mujoco.MjSpec.from_file(m.file) if m.file else mujoco.MjSpec.from_string(m.xml or "")
            frame = w.add_frame(pos=list(pos))
            inner = m.prefix or f"mjcf{k}_"  # MuJoCo warns (and writes a log file) on an empty prefix
            ms.attach(child, frame=frame, prefix=inner)
            for name in m.bodies + m.joints:
                self._alias[name] = inner + name[len(m.prefix):]
        for cam in sp.cameras:
            pos = np.asarray(cam.pos, float)
            fwd = _unit(tuple(np.asarray(cam.look_at, float) - pos))
            right = np.cross(fwd, (0.0, 0.0, 1.0))
            if np.linalg.norm(right) < 1e-6:
                right = np.array([1.0, 0.0, 0.0])
            right = right / np.linalg.norm(right)
            up = np.cross(right, fwd)
            w.add_camera(name=cam.name, pos=list(pos), xyaxes=list(right) + list(up), fovy=cam.fovy)

    def _geom(self, ms: mujoco.MjSpec, body: Any, b: S.BodySpec, d: dict[str, Any]) -> None:
        g = mujoco.mjtGeom
        size = d["size"]
        kw: dict[str, Any] = dict(name=f"{b.name}_geom", friction=[d["friction"], 0.005, 0.0001], rgba=list(b.color),
                                  condim=3)
        if b.shape == "box":
            kw.update(type=g.mjGEOM_BOX, size=[s / 2 for s in size])
        elif b.shape == "cylinder":
            kw.update(type=g.mjGEOM_CYLINDER, size=[size[0], size[1] / 2, 0])
        elif b.shape == "capsule":
            kw.update(type=g.mjGEOM_CAPSULE, size=[size[0], size[1] / 2, 0])
        elif b.shape == "sphere":
            kw.update(type=g.mjGEOM_SPHERE, size=[size[0], 0, 0])
        else:
            ms.add_mesh(name=f"{b.name}_mesh", file=b.mesh, scale=[b.scale] * 3)
            kw.update(type=g.mjGEOM_MESH, meshname=f"{b.name}_mesh")
        if d["mass"] is not None:
            kw["mass"] = d["mass"]
        body.add_geom(**kw)

    def nominal_frame(self) -> np.ndarray:
        return self.origin.copy()

    def palm_home(self) -> tuple[float, float, float]:
        return self.palm  # type: ignore[return-value]

    def bind(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        mujoco.mj_forward(model, data)
        self._model, self._data = model, data
        self._geoms: dict[str, set[int]] = {}
        self._body: dict[str, int] = {}
        alias = getattr(self, "_alias", {})
        for name in self.spec.body_names():
            bid = model.body(alias.get(name, name)).id
            self._body[name] = bid
            self._geoms[name] = {i for i in range(model.ngeom) if model.geom_bodyid[i] == bid}
        for f in self.spec.fingers:
            try:
                gid = model.geom(self.finger_tip_geoms.get(f.name, f"tip_{f.name}")).id
            except KeyError:
                continue  # a finger of the scene the task does not use
            self._geoms[f.name] = {gid}
            self._body[f.name] = -1 - gid  # a finger: its tip geom
        self._pos0 = {n: self._pos(n).copy() for n in self._body}
        self._quat0 = {n: self._quat_of(n).copy() for n in self._body}
        self._jadr = {}
        for name in self.spec.joint_names():
            j = model.joint(alias.get(name, name))
            self._jadr[name] = (int(model.jnt_qposadr[j.id]), int(model.jnt_type[j.id]))
        self._mem: dict[int, list[float]] = {}  # node id -> [since (held) | ever flag]
        h = float(model.opt.timestep)
        self._every = max(1, int(round(CHECK_PERIOD / h))) * h  # s between two updates
        self._t_bind, self._k = float(data.time), 1
        self._due = self._t_bind + self._every - 0.5 * h  # the first update's time, less half a step
        self._half = 0.5 * h
        self._preds = [p.tree for p in ([self.spec.success] if self.spec.success else [])] + \
                      [f.when.tree for f in self.spec.failures]
        self._memo_nodes = [n for t in self._preds for n in Pr.walk(t) if isinstance(n, (Pr.Held, Pr.Ever))]

    def _pos(self, name: str) -> np.ndarray:
        b = self._body[name]
        return self._data.xpos[b] if b >= 0 else self._data.geom_xpos[-1 - b]

    def _quat_of(self, name: str) -> np.ndarray:
        b = self._body[name]
        if b >= 0:
            return self._data.xquat[b]
        q = np.zeros(4)
        mujoco.mju_mat2Quat(q, self._data.geom_xmat[-1 - b])
        return q

    def before_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        pass

    def after_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Advance the predicates that remember, every `CHECK_PERIOD` since `bind` (at the
        first call at or after each such time: the hooks run once a control period)."""
        t = data.time
        if t < self._due or not self._memo_nodes:
            return
        while self._due <= t:
            self._k += 1
            self._due = self._t_bind + self._k * self._every - self._half
        for n in self._memo_nodes:
            self._update(n, t)

    def _update(self, n: Any, t: float) -> None:
        v = self.evaluate(n.item, t)
        m = self._mem.setdefault(id(n), [math.inf] if isinstance(n, Pr.Held) else [0.0])
        if isinstance(n, Pr.Held):
            m[0] = min(m[0], t) if v else math.inf
        elif v:
            m[0] = 1.0

    # --- predicates
    def measure(self, m: Pr.Measure) -> float:
        """The value of a measure now (SI: m, rad)."""
        if m.fn == "joint":
            adr, _ = self._jadr[m.name]
            return float(self._data.qpos[adr])
        p = self._pos(m.name)
        p0 = self._pos0[m.name]
        if m.fn == "rise":
            return float(p[2] - p0[2])
        if m.fn == "moved":
            return float(np.linalg.norm(p - p0))
        if m.fn == "position":
            return float(p["xyz".index(m.axis or "z")] - self.origin["xyz".index(m.axis or "z")])
        q, q0 = self._quat_of(m.name), self._quat0[m.name]
        if m.fn == "tilt":
            z, z0 = _rotate(q, np.array([0.0, 0.0, 1.0])), _rotate(q0, np.array([0.0, 0.0, 1.0]))
            return math.acos(max(-1.0, min(1.0, float(np.dot(z, z0)))))
        dot = abs(float(np.dot(q, q0)))
        return 2.0 * math.acos(min(1.0, dot))

    def contact(self, a: str, b: str) -> bool:
        d = self._data
        ga, gb = self._geoms.get(a, set()), self._geoms.get(b, set())
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if (g1 in ga and g2 in gb) or (g1 in gb and g2 in ga):
                return True
        return False

    def evaluate(self, n: Any, t: float | None = None) -> bool:
        if isinstance(n, Pr.Compare):
            v = self.measure(n.measure)
            return {"<": v < n.value, "<=": v <= n.value, ">": v > n.value, ">=": v >= n.value}[n.op]
        if isinstance(n, Pr.Contact):
            return self.contact(n.a, n.b)
        if isinstance(n, Pr.Not):
            return not self.evaluate(n.item, t)
        if isinstance(n, Pr.All):
            return all(self.evaluate(x, t) for x in n.items)
        if isinstance(n, Pr.AnyOf):
            return any(self.evaluate(x, t) for x in n.items)
        now = float(self._data.time) if t is None else t
        m = self._mem.get(id(n))
        if isinstance(n, Pr.Held):
            since = m[0] if m else math.inf
            return since <= now - n.duration + 1e-9
        if isinstance(n, Pr.Ever):
            return bool(m and m[0]) or self.evaluate(n.item, t)
        raise AssertionError(n)  # pragma: no cover

    def measures(self) -> dict[str, float]:
        out: dict[str, float] = {}
        for tree in self._preds:
            for n in Pr.walk(tree):
                if isinstance(n, Pr.Compare):
                    m = n.measure
                    key = f"{m.fn}({m.name})" + (f".{m.axis}" if m.axis else "")
                    out[key] = self.measure(m)
        return out

    def verdict(self, model: mujoco.MjModel, data: mujoco.MjData) -> Verdict:
        t = float(data.time)
        for n in self._memo_nodes:
            self._update(n, t)
        ms = self.measures()
        sp = self.spec
        if sp.success is not None and self.evaluate(sp.success.tree, t):
            return Verdict(True, None, ms, f"success: {sp.success.text}")
        for f in sp.failures:
            if self.evaluate(f.when.tree, t):
                return Verdict(False, f.cls, ms, f"{f.cls}: {f.when.text}")
        shown = ", ".join(f"{k} = {_show(k, v)}" for k, v in ms.items())
        return Verdict(False, sp.otherwise, ms, f"not: {sp.success.text if sp.success else 'success'} ({shown})")


def _show(key: str, v: float) -> str:
    if key.startswith(("rotation", "tilt")):
        return f"{math.degrees(v):.1f} deg"
    return f"{1000 * v:.1f} mm"


def _unit(v: tuple[float, ...]) -> tuple[float, float, float]:
    a = np.asarray(v, float)
    n = float(np.linalg.norm(a)) or 1.0
    return tuple(float(x) for x in a / n)  # type: ignore[return-value]


class DataKit:
    """The trial runner's kit of a scene file (`primdsl.sim.scenes.SceneKit`)."""

    OVERRIDES: frozenset[str] = frozenset()

    def __init__(self, spec: S.SceneSpec) -> None:
        self.spec = spec
        self.NAME = spec.name
        self.VERDICT_SETTLE = spec.settle

    def make_scene(self, seed: int) -> DataScene:
        return DataScene(self.spec, seed)

    def make_hand(self, hs: HandSpec) -> SimHand:
        """Sphere tips at the file's start positions (relative to the palm's start); the
        profile gives axes, force sensing and the force limit. Profile fingers the task does
        not use are parked above the palm, out of the scene's way."""
        palm = np.array([q.lo for q in self.spec.palm])
        by_name = {f.name: f for f in self.spec.fingers}
        out = []
        for mf in hs.fingers:
            f = by_name.get(mf.task)
            if f is None:
                raise ValueError(f"scene {self.spec.name!r} has no finger {mf.task!r}")
            home = tuple(float(v) for v in np.array([q.lo for q in f.start]) - palm)
            fric = f.friction.lo if f.friction.fixed else (f.friction.lo + f.friction.hi) / 2
            out.append(SimFinger(name=mf.task, hand_finger=mf.hand_finger, axes=mf.axes, home=home,  # type: ignore[arg-type]
                                 force_sensing=mf.force_sensing, tip_size=(f.radius.lo,), friction=fric,
                                 max_force=mf.max_force if mf.max_force is not None else DEFAULT_MAX_FORCE,
                                 travel=f.travel))
        taken = {f.name for f in out}
        for k, u in enumerate(hs.unused):
            name = u.hand_finger if u.hand_finger not in taken else f"{u.hand_finger}_parked"
            out.append(SimFinger(name=name, hand_finger=u.hand_finger, axes=u.axes,
                                 home=(0.02 * (k - 1), 0.0, 0.05), force_sensing=u.force_sensing,
                                 tip_size=(0.004,), used=False, travel=0.05))
        return SimHand(name=hs.name, fingers=tuple(out), arm_axes=hs.arm_axes, palm_home=self.palm_tuple())

    def palm_tuple(self) -> tuple[float, float, float]:
        return tuple(q.lo for q in self.spec.palm)  # type: ignore[return-value]

    def truth(self, scene: DataScene, backend: Any) -> dict[str, Any]:
        return {f"rise({n})": scene.measure(Pr.Measure("rise", n)) for n in scene.spec.fault_bodies}

    def judge(self, scene: DataScene, backend: Any, program: Any, result: Any, marks: list) -> Verdict:
        return scene.verdict(backend.model, backend.data)
