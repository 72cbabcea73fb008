"""`ArticulatedBackend`: the `primdsl.backend.Backend` protocol on an MJCF hand model's own
bodies, with task-space hybrid control per finger: p axes by operational-space control
through the fingertip Jacobian, f axes by the commanded force plus PI feedback on the
sensed force, i axes as the rig's impedance, a null-space posture, a palm that follows
fingers leaving their reach, and a count of contacts no sensor sees, whose links are
pushed off what they touch (link-contact avoidance). Ramps, dithers and
noise are `MujocoBackend`'s. The laws and the gain set: docs/articulated.md.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Sequence

import mujoco
import numpy as np

from primdsl.records import record
from primdsl.backend import AXES, HAND, AxisCommand, FingerInfo
from primdsl.sim.backend import _F, MujocoBackend, TraceHook
from primdsl.sim.rig import RigGains
from primdsl.sim.scene import Scene, SimHand

from .mount import PREFIX, ArticulatedLayout, build_articulated


@record(kw_only=False)
class ArticulatedGains:
    """One gain set for every shipped task, at 1 ms and 2 ms control periods."""

    kp: float = 4.0e4  # 1/s^2, p-axis stiffness per unit effective mass
    kd: float = 400.0  # 1/s, p-axis damping per unit effective mass
    force_p: float = 0.3  # f axes: proportional feedback on the sensed force
    force_i: float = 100.0  # 1/s, f axes: integral feedback (in contact)
    integral_limit: float = 3.0  # N
    windup_speed: float = 0.02  # m/s: an f axis moving this fast the error's way does not integrate,
    windup_decay: float = 0.02  # s: and its integral decays with this time constant
    contact_force: float = 0.05  # N, sensed force above which a tip is in contact
    null_kp: float = 100.0  # 1/s^2, null-space posture stiffness (mass-weighted)
    null_kd: float = 20.0  # 1/s, null-space damping (mass-weighted)
    #: kg, floor of an axis's effective mass: at kp the rig's tip stiffness (2000 N/m); the
    #: Allegro's light axes (about 0.01 kg) were 400 N/m, too soft for a fixed surface
    min_mass: float = 0.05
    max_mass: float = 0.5  # kg, ceiling (near a singular posture)
    dynamics_every: int = 10  # control periods between two Lambda / null-space updates
    contact_every: int = 10  # control periods between two unseen-contact scans
    ik_iterations: int = 400
    reach_samples: int = 3000  # joint configurations sampled per finger for its reach
    reach_quantile: float = 0.1  # the reach box: these quantiles of the samples per axis
    follow_speed: float = 0.3  # m/s, fastest the palm follows its fingers' targets
    unseen_force: float = 1.0  # N: an unseen contact this strong is a failure cause
    #: link-contact avoidance: a mapped finger's link other than its sensed tip touching
    #: something outside the hand (the unseen-contact scan) is pushed off along the contact
    #: normal. In the null space: `link_push` N per contact plus `link_push_ratio` times the
    #: contact's normal force (at most `link_push_max`), applied at the contact point
    #: (J_c^T F) and projected with the posture torque (off: alone it changed none of six towel
    #: trials, the fold's normal lies in the fingertip task's space). By the palm (a task that declares
    #: a plane): its follow offset moves along the pushes at `link_palm_speed` within the
    #: interval that keeps every target in reach. Contacts weaker than `link_push_above` N
    #: are left alone; after the contacts end both decay with `link_push_decay` s
    link_push: float = 0.0  # N per contact
    link_push_ratio: float = 0.0  # times the contact's normal force
    link_push_max: float = 5.0  # N, the largest push per contact
    link_push_above: float = 0.0  # N: contacts weaker than this are not pushed off
    link_push_decay: float = 0.05  # s
    link_palm_speed: float = 0.02  # m/s; 0: off
    reach_tolerance: float = 0.005  # m: a reach conflict this large is a failure cause


class ArticulatedBackend(MujocoBackend):
    """A `Backend` on an articulated MJCF hand in a MuJoCo scene (module docstring)."""

    follows_ramps = True

    def __init__(self, scene: Scene, hand: SimHand, model_path: str | Path,
                 finger_joints: dict[str, tuple[str, ...]], seed: int, noise: float | None = None,
                 control_period: float = 0.001, *, gains: RigGains = RigGains(),
                 control: ArticulatedGains = ArticulatedGains(), tip_sensors: bool = False,
                 plane: str | None = None,
                 view: bool = False, realtime: bool = False, trace: TraceHook | None = None,
                 max_speed: float = 100.0, speed_check_every: int = 8, time_physics: bool = False) -> None:
        self.ctl = control
        used = SimHand(hand.name, tuple(f for f in hand.fingers if f.used), hand.arm_axes, hand.palm_home)
        spec = self._begin(scene, used, gains, seed, noise, control_period, trace, (0.0, 0.0, 0.0), max_speed,
                           speed_check_every, time_physics)
        self.layout: ArticulatedLayout = build_articulated(
            spec, self.hand, model_path, finger_joints, self.origin, tuple(self.palm_home), gains,
            tip_sensors=tip_sensors, plane=plane)
        self.hand = SimHand(self.hand.name, tuple(dataclasses.replace(f, home=self.layout.homes[f.name])
                                                  for f in self.hand.fingers), self.hand.arm_axes, self.hand.palm_home)
        self._compile(spec, time_physics)
        self._setup_fingers()
        self._reach_homes()
        self._setup_channels()
        self._in_plane = tuple(a for a in AXES if self.layout.plane is None or a in self.layout.plane)
        for f in self.hand.fingers:  # a planar task: the axis across the plane holds its home
            for a in AXES:
                if a not in self._in_plane:
                    self._route.pop((f.name, a), None)
        self._setup_controller()
        self._sample_workspace()
        self._bind_scene()
        self._last_time = float(self.data.time)
        self.unseen: dict[str, list[float]] = {}
        self.first_unseen: tuple | None = None  # (body, force, state, time) of the first above `unseen_force`
        self.first_conflict: tuple | None = None  # (axis, missing, state, time) of the first reach conflict
        self._init_run_state(view, realtime)

    # ----------------------------------------------------------------- setup
    def _setup_fingers(self) -> None:
        m = self.model
        lay = self.layout
        self._site = {f.task: m.site(f.site).id for f in lay.fingers}
        self._dofs = {f.task: np.array([m.jnt_dofadr[m.joint(j).id] for j in f.joints]) for f in lay.fingers}
        self._qadr = {f.task: np.array([m.jnt_qposadr[m.joint(j).id] for j in f.joints]) for f in lay.fingers}
        self._radius = {f.task: f.radius for f in lay.fingers}
        self._hand_geoms = np.zeros(m.ngeom, dtype=bool)
        hand_bodies = {m.body(b).id for b in lay.hand_bodies}
        for g in range(m.ngeom):
            if int(m.geom_bodyid[g]) in hand_bodies:
                self._hand_geoms[g] = True
        self._own = {}
        for f in lay.fingers:  # the model's own sensors, where no tip sensor was added
            own = lay.own_sensors.get(f.task)
            if own is not None and f.task not in lay.tip_sensors:
                sensor, kind, site = own
                self._own[f.task] = (int(m.sensor_adr[m.sensor(sensor).id]), kind, m.site(site).id,
                                     m.body(f.tip_body).id, np.asarray(f.axis, float))
        self._tip_mask = np.zeros(m.ngeom, dtype=bool)
        for g in lay.tip_geoms.values():
            self._tip_mask[m.geom(g).id] = True
        self._body_of_hand = np.zeros(m.nbody, dtype=bool)
        for b in hand_bodies | {m.body("palm").id}:
            self._body_of_hand[b] = True
        # the bodies a mapped finger's joints move (a contact on one of them can be pushed off)
        mapped_dofs = {int(x) for v in self._dofs.values() for x in v}
        self._finger_body = np.zeros(m.nbody, dtype=bool)
        for b in range(1, m.nbody):
            a = b
            while a > 0 and not self._finger_body[b]:
                for j in range(int(m.body_jntadr[a]), int(m.body_jntadr[a]) + int(m.body_jntnum[a])):
                    if int(m.jnt_dofadr[j]) in mapped_dofs:
                        self._finger_body[b] = True
                a = int(m.body_parentid[a])

    def _reach_homes(self) -> None:
        """Inverse kinematics at build time: each mapped fingertip at its home (task frame),
        from the nominal posture, damped least squares within the joint ranges; unused
        joints parked (their own servos' targets)."""
        m, d = self.model, self.data
        for j, a in {**self.layout.nominal, **self.layout.park}.items():
            d.qpos[m.jnt_qposadr[m.joint(j).id]] = a
        park = self.layout.park
        for a in range(m.nu):  # the model's remaining servos hold the parked posture
            if m.actuator_biastype[a] != mujoco.mjtBias.mjBIAS_AFFINE:
                continue
            trn, tid = int(m.actuator_trntype[a]), int(m.actuator_trnid[a, 0])
            if trn == mujoco.mjtTrn.mjTRN_JOINT:
                jn = m.joint(tid).name
                if jn in park:
                    d.ctrl[a] = park[jn]
            elif trn == mujoco.mjtTrn.mjTRN_TENDON:  # a tendon over joints: its length there
                adr, num = m.tendon_adr[tid], m.tendon_num[tid]
                js = [(m.joint(int(m.wrap_objid[w])).name, float(m.wrap_prm[w])) for w in range(adr, adr + num)
                      if m.wrap_type[w] == mujoco.mjtWrap.mjWRAP_JOINT]
                if js and all(n in park for n, _ in js):
                    d.ctrl[a] = sum(c * park[n] for n, c in js)
        jac = np.zeros((3, m.nv))
        jacr = np.zeros((3, m.nv))
        for f in self.hand.fingers:
            site, dofs, qadr = self._site[f.name], self._dofs[f.name], self._qadr[f.name]
            fm = next(x for x in self.layout.fingers if x.task == f.name)
            target = self.origin + self.palm_home + np.asarray(f.home, float)
            jids = [m.joint(j).id for j in fm.joints]
            lo = np.array([m.jnt_range[j, 0] for j in jids])
            hi = np.array([m.jnt_range[j, 1] for j in jids])
            # coupled joints (one actuator over two joints, tied by an equality) move as one
            follows = {b: a for a, b in self.layout.coupled}
            names = list(fm.joints)
            master = [names.index(PREFIX + follows[n[len(PREFIX):]]) if n[len(PREFIX):] in follows
                      and PREFIX + follows[n[len(PREFIX):]] in names else k for k, n in enumerate(names)]
            free = sorted(set(master))
            red = np.zeros((len(names), len(free)))  # joint angles = red @ free variables
            for k, mk in enumerate(master):
                red[k, free.index(mk)] = 1.0
            q_nom = d.qpos[qadr].copy()
            d.qpos[qadr] = red @ q_nom[free]
            body = m.body(fm.tip_body).id
            axis_local = np.asarray(fm.axis, float)
            # a pad lies along its task axis: its axis has no component along the other two
            across = [np.eye(3)[k] for k in range(3) if fm.pad_axis is not None and "xyz"[k] != fm.pad_axis]
            for _ in range(self.ctl.ik_iterations):
                mujoco.mj_kinematics(m, d)
                mujoco.mj_comPos(m, d)
                err = [target - d.site_xpos[site]]
                mujoco.mj_jacSite(m, d, jac, jacr, site)
                rows = [jac[:, dofs] @ red]
                if across:
                    a = d.xmat[body].reshape(3, 3) @ axis_local
                    for e in across:
                        err.append(np.array([-0.05 * float(a @ e)]))  # 50 mm per unit: a pad's length
                        rows.append(0.05 * (np.cross(a, e) @ jacr[:, dofs] @ red)[None, :])
                e_all = np.concatenate(err)
                if float(np.linalg.norm(e_all)) < 1e-5:
                    break
                j = np.vstack(rows)
                # damped least squares, a pull toward the nominal posture in the null space
                jj = j @ j.T + 1e-4 * np.eye(len(e_all))
                dq = j.T @ np.linalg.solve(jj, e_all)
                null = np.eye(len(free)) - j.T @ np.linalg.solve(jj, j)
                x = d.qpos[qadr][free]
                dq += 0.05 * null @ (q_nom[free] - x)
                d.qpos[qadr] = np.clip(red @ (x + 0.5 * dq), lo, hi)
        for f in self.layout.fingers:
            self.layout.nominal.update({j: float(d.qpos[m.jnt_qposadr[m.joint(j).id]]) for j in f.joints})
        mujoco.mj_forward(m, d)

    def _setup_controller(self) -> None:
        m, d, c = self.model, self.data, self.ctl
        lay = self.layout
        self._fingers_list = [f.task for f in lay.fingers]
        nf = len(self._fingers_list)
        self._jac = np.zeros((3, m.nv))
        self._M = np.zeros((m.nv, m.nv))
        self._bias_act = {}
        for f in lay.fingers:
            self._bias_act[f.task] = np.array([m.actuator(f"bias_{j[len('hand/'):]}").id for j in f.joints])
        b_ids = np.concatenate([self._bias_act[f] for f in self._fingers_list]) if nf else np.zeros(0, int)
        self._b0 = int(b_ids.min()) if nf else 0
        if nf and list(b_ids) != list(range(self._b0, self._b0 + len(b_ids))):
            raise AssertionError("bias motors are not contiguous")
        self._ctrl_bias = d.ctrl[self._b0:self._b0 + len(b_ids)]
        self._all_dofs = np.concatenate([self._dofs[f] for f in self._fingers_list]) if nf else np.zeros(0, int)
        self._q_nom = np.array([lay.nominal[j] for f in lay.fingers for j in f.joints])
        self._all_qadr = np.concatenate([self._qadr[f] for f in self._fingers_list]) if nf else np.zeros(0, int)
        # channel indices per finger (x, y, z)
        self._ch_of = {f: [self._finger_ch[f][a] for a in AXES] for f in self._fingers_list}
        self._fcmd = [0.0] * self._nc
        self._fint = [0.0] * self._nc
        self._fchan: list[int] = []  # channels in f mode
        self._ch_axis = [0] * self._nc
        self._ch_finger = [None] * self._nc
        for f, chs in self._ch_of.items():
            for k, i in enumerate(chs):
                self._ch_axis[i] = k
                self._ch_finger[i] = f
        self.follow = [0.0, 0.0, 0.0]
        self._palm_axes_of = {i: AXES.index(a) for a, i in self._palm_axis_ch.items()}
        self._palm_by_axis = [self._palm_axis_ch.get(a) for a in AXES]
        self._palm_ch = []
        self._tick = 0
        self._nfing = nf
        self._sites = [self._site[f] for f in self._fingers_list]
        self._J = np.zeros((3 * nf, m.nv))
        self._jrows = [self._J[3 * k:3 * k + 3] for k in range(nf)]
        self._X = np.zeros((3 * nf, m.nv))
        self._v = np.zeros(m.nv)
        self._tau0 = np.zeros(m.nv)
        self._tau_link = np.zeros(m.nv)  # the link-contact push, joint torques (J_c^T F)
        self._link_on = False  # the push is not zero
        self._link_dir = np.zeros(3)  # the push's direction (sum of the forces), world axes
        self._link_w = 0.0  # 1 while a scan finds a link contact, decaying after it
        self._jac_c = np.zeros((3, m.nv))
        self._link_keep = math.exp(-self.control_period * c.contact_every / c.link_push_decay) \
            if c.link_push_decay > 0 else 0.0
        self._link_torque = c.link_push > 0 or c.link_push_ratio > 0
        # the palm's part for a planar task only: its palm follows its fingers in the plane
        # (the cap, not planar, with it on the Allegro: 179 of 200 against 195; docs/articulated.md)
        self._link_palm = c.link_palm_speed > 0 and self.layout.plane is not None
        self._link_pushes = (self._link_torque or self._link_palm) and nf > 0
        self._blk = np.arange(nf)
        self._i3 = np.arange(3)
        self._eye3 = np.eye(3)
        self._arm_dofs = np.array([m.jnt_dofadr[m.joint(f"palm_{a}").id] for a in self.hand.arm_axes], dtype=int)
        self._fch = [i for f in self._fingers_list for i in self._ch_of[f]]
        self._f0 = self._fch[0] if self._fch else 0
        if self._fch != list(range(self._f0, self._f0 + len(self._fch))):
            raise AssertionError("finger channels are not contiguous")
        self._update_dynamics()

    # ------------------------------------------------------------- control
    def _update_dynamics(self) -> None:
        """Lambda per finger -> p-axis gains; the null-space posture torque and the
        velocity-product bias -> the bias motors. All fingers at once: one Jacobian row
        block per finger, M^-1 J^T and M x by MuJoCo (mj_solveM, mj_mulM), 3x3 blocks
        inverted in one batch."""
        m, d, c = self.model, self.data, self.ctl
        J, X, nf = self._J, self._X, self._nfing
        for k, site in enumerate(self._sites):
            mujoco.mj_jacSite(m, d, self._jrows[k], None, site)
        J[:, self._arm_dofs] = 0.0  # the arm is position-held: the fingers' own mass
        mujoco.mj_solveM(m, d, X, J)  # rows of (M^-1 J^T)^T
        A = (J @ X.T).tolist()
        lams = []
        diag = []
        lo, hi = c.min_mass, c.max_mass
        for k in range(nf):  # 3x3 inverses in plain floats (cheaper than numpy at this size)
            r = 3 * k
            a, b, cc = A[r][r:r + 3]
            dd, e, f = A[r + 1][r:r + 3]
            g, h, i = A[r + 2][r:r + 3]
            a += 1e-6
            e += 1e-6
            i += 1e-6
            co = (e * i - f * h, -(dd * i - f * g), dd * h - e * g)
            det = a * co[0] + b * co[1] + cc * co[2]
            inv = 1.0 / det if det > 1e-12 else 1e12
            L = ((co[0] * inv, (cc * h - b * i) * inv, (b * f - cc * e) * inv),
                 (co[1] * inv, (a * i - cc * g) * inv, (cc * dd - a * f) * inv),
                 (co[2] * inv, (b * g - a * h) * inv, (a * e - b * dd) * inv))
            lams.append(L)
            for j in range(3):
                x = L[j][j]
                diag.append(lo if not x > lo else (hi if x > hi else x))
        # null space: tau0 = M (kn (q_nom - q) - dn qdot) on the fingers' joints
        v = self._v
        v[self._all_dofs] = c.null_kp * (self._q_nom - d.qpos[self._all_qadr]) - c.null_kd * d.qvel[self._all_dofs]
        tau0 = self._tau0
        mujoco.mj_mulM(m, d, tau0, v)
        if self._link_on and self._link_torque:  # links pushed off what they touch, in the same null space
            tau0 += self._tau_link
        tau0[self._arm_dofs] = 0.0
        w = (X @ tau0).tolist()  # J M^-1 tau0
        y = []
        for k, L in enumerate(lams):  # Lambda J M^-1 tau0
            w0, w1, w2 = w[3 * k:3 * k + 3]
            y += [L[0][0] * w0 + L[0][1] * w1 + L[0][2] * w2, L[1][0] * w0 + L[1][1] * w1 + L[1][2] * w2,
                  L[2][0] * w0 + L[2][1] * w1 + L[2][2] * w2]
        tau = tau0 - J.T @ np.array(y)
        dofs = self._all_dofs
        self._ctrl_bias[:] = tau[dofs] + d.qfrc_bias[dofs] - d.qfrc_gravcomp[dofs]
        kp0, kv0, f0 = self._kp0, self._kv0, self._f0
        gkp, gkd = c.kp, c.kd
        mode, a0, gain, bias, K, D = self._mode, self._a0, self._gain, self._bias, self._K, self._D
        for k, x in enumerate(diag):
            i = f0 + k
            kp0[i] = kp = x * gkp
            kv0[i] = kv = x * gkd
            if mode[i] == 0:  # p axes: the gains follow the effective mass
                a = a0 + i
                gain[a, 0] = kp
                bias[a, 1] = -kp
                bias[a, 2] = -kv
                K[i], D[i] = kp, kv
        self.effective_mass = diag

    def _sample_workspace(self) -> None:
        """Per mapped finger, fingertip positions over its joint ranges (relative to the
        palm at home, task axes): the reach `follow` keeps each target inside."""
        from .reach import sample_reach

        m = self.model
        rng = np.random.default_rng(12345)
        self.reach = {}
        lo_q, hi_q = {}, {}
        for fm in self.layout.fingers:
            pts = sample_reach(m, self.data, [m.joint(j).id for j in fm.joints], self._site[fm.task],
                               self.ctl.reach_samples, rng)
            pts -= self.origin + self.palm_home  # relative to the (virtual) palm at home
            self.reach[fm.task] = pts
            lo_q[fm.task] = np.quantile(pts, self.ctl.reach_quantile, axis=0)
            hi_q[fm.task] = np.quantile(pts, 1.0 - self.ctl.reach_quantile, axis=0)
        self._reach_min = [self.reach[f].min(axis=0).tolist() for f in self._fingers_list]
        self._reach_max = [self.reach[f].max(axis=0).tolist() for f in self._fingers_list]
        self._reach_lo = [lo_q[f].tolist() for f in self._fingers_list]
        self._reach_hi = [hi_q[f].tolist() for f in self._fingers_list]
        self._palm_ch = [(AXES.index(a), self._palm_axis_ch[a]) for a in self.hand.arm_axes]
        self.follow = [0.0, 0.0, 0.0]

    def _update_follow(self) -> None:
        """The palm moves with fingers whose targets leave their reach: per arm axis the
        offset that puts every p/i target inside its finger's reach box (the nearest to the
        offset now; the middle of the conflict when no offset fits), rate limited."""
        pos, base, mode = self._ctrl_pos, self._base, self._mode
        step = self.ctl.follow_speed * self.control_period * self.ctl.dynamics_every
        hp = self._hand_target
        palm_push = None
        if self._link_on and self._link_palm:  # a link pushed off: the palm helps
            n = float(np.linalg.norm(self._link_dir))
            if n > 1e-9:
                palm_push = (self._link_dir * (self._link_w / n * self.ctl.link_palm_speed * self.control_period
                                               * self.ctl.dynamics_every)).tolist()
        for k, pi in self._palm_ch:
            lo, hi = -math.inf, math.inf
            lo_all, hi_all = -math.inf, math.inf  # against the whole sampled reach: out of reach for sure
            for n, f in enumerate(self._fingers_list):
                i = self._ch_of[f][k]
                if mode[i] == _F or (f, AXES[k]) not in self._route:
                    continue
                t = pos[i] + base[i] - hp[k]  # the target relative to the commanded palm
                lo = max(lo, t - self._reach_hi[n][k])
                hi = min(hi, t - self._reach_lo[n][k])
                lo_all = max(lo_all, t - self._reach_max[n][k])
                hi_all = min(hi_all, t - self._reach_min[n][k])
            if lo_all - hi_all > self.ctl.reach_tolerance and self.first_conflict is None:
                self.first_conflict = ("xyz"[k], lo_all - hi_all, self.state, self.time())
            cur = self.follow[k]
            if lo == -math.inf and hi == math.inf:
                want = cur
            elif lo <= hi:
                want = min(max(cur, lo), hi)
                if palm_push is not None:
                    want = min(max(want + palm_push[k], lo), hi)
            else:
                want = 0.5 * (lo + hi)
            new = cur + max(-step, min(step, want - cur))
            if new != cur:
                self.follow[k] = new
                a = self._a0 + pi
                self._bias[a, 0] = self._K[pi] * new

    def _apply(self, i: int, cmd: AxisCommand, base: float) -> None:
        super()._apply(i, cmd, base)
        if self._ch_finger[i] is None:
            a = self._a0 + i
            self._bias[a, 0] = self._K[i] * self.follow[self._palm_axes_of[i]] if self._mode[i] != _F else 0.0
            return
        if cmd.mode == "f":
            self._fcmd[i] = float(cmd.force)
            if i not in self._fchan:
                self._fint[i] = 0.0
                self._fchan.append(i)
        elif i in self._fchan:
            self._fchan.remove(i)

    def _force_feedback(self) -> None:
        c = self.ctl
        mot = self._ctrl_mot
        lim = c.integral_limit
        dt = self.control_period
        cache: dict = {}
        for i in self._fchan:
            f = self._ch_finger[i]
            fs = cache.get(f)
            if fs is None:
                fs = cache[f] = self.force(f)
            s = fs[self._ch_axis[i]]
            fc = self._fcmd[i]
            e = fc - s
            # the integral only in contact; while the force falls short and the tip runs the
            # way it pushes (the object gives way: a thread let go) it is no force bias and decays
            if e * fc > 0 and e * (vel := float(self._J[i - self._f0] @ self.data.qvel)) > 0 \
                    and abs(vel) > c.windup_speed:
                self._fint[i] *= 1.0 - dt / c.windup_decay
            elif abs(s) > c.contact_force:
                v = self._fint[i] + c.force_i * e * dt
                self._fint[i] = lim if v > lim else (-lim if v < -lim else v)
            mot[i] = fc + c.force_p * e + self._fint[i]

    def step(self) -> None:
        if self._fchan:
            self._force_feedback()
        self._tick += 1
        if not self._tick % self.ctl.dynamics_every:
            self._update_dynamics()
            if self._palm_ch:
                self._update_follow()
        super().step()
        if not self._tick % self.ctl.contact_every:
            self._scan_contacts()

    def _scan_contacts(self) -> None:
        pushed = self._scan_hits()
        if self._link_on and not pushed:  # the contacts ended: the push decays
            self._link_w *= self._link_keep
            self._tau_link *= self._link_keep
            if self._link_w < 0.01:
                self._tau_link[:] = 0.0
                self._link_dir[:] = 0.0
                self._link_w = 0.0
                self._link_on = False

    def _scan_hits(self) -> bool:
        """Count the contacts no sensor sees; with link-contact avoidance on, set the push off
        them (True when there is one)."""
        d = self.data
        n = d.ncon
        if not n:
            return False
        geom = d.contact.geom[:n]
        hand = self._hand_geoms[geom]
        one = hand[:, 0] ^ hand[:, 1]  # hand against something else
        if not one.any():
            return False
        tips = self._tip_mask[geom].any(axis=1)
        hits = np.nonzero(one & ~tips)[0]
        if not len(hits):
            return False
        m, c = self.model, self.ctl
        f6 = np.zeros(6)
        pushed = False
        for k in hits:
            side = 0 if hand[k, 0] else 1
            g = int(geom[k, side])
            mujoco.mj_contactForce(m, d, int(k), f6)
            b = int(m.geom_bodyid[g])
            body = m.body(b).name
            rec = self.unseen.setdefault(body, [0, 0.0])
            rec[0] += 1
            f = abs(float(f6[0]))
            rec[1] = max(rec[1], f)
            if f > c.unseen_force and self.first_unseen is None:
                self.first_unseen = (body, f, self.state, self.time())
            if self._link_pushes and self._finger_body[b] and f >= c.link_push_above:
                # the normal points from geom 0 to geom 1: away from the other geom for the link
                nrm = d.contact.frame[k, :3] * (-1.0 if side == 0 else 1.0)
                push = max(min(c.link_push + c.link_push_ratio * f, c.link_push_max), 1e-3) * nrm
                if not pushed:
                    self._tau_link[:] = 0.0
                    self._link_dir[:] = 0.0
                    pushed = True
                if self._link_torque:
                    mujoco.mj_jac(m, d, self._jac_c, None, d.contact.pos[k], b)
                    self._tau_link[self._all_dofs] += push @ self._jac_c[:, self._all_dofs]
                self._link_dir += push
        if pushed:
            self._link_on = True
            self._link_w = 1.0
        return pushed

    # ------------------------------------------------------------- protocol
    def fingers(self) -> Sequence[FingerInfo]:
        out = [FingerInfo(f.name, self._in_plane, f.force_sensing and f.name in self._read_names(), f.max_force,
                          tip_radius=self._radius[f.name], tip_flat=()) for f in self.hand.fingers]  # round end caps
        if self.hand.arm_axes:
            out.append(FingerInfo(HAND, tuple(a for a in AXES if a in self.hand.arm_axes), False))
        return out

    def _read_names(self) -> set[str]:
        return set(self.layout.tip_sensors) | set(self._own)

    def force(self, finger: str):
        own = self._own.get(finger)
        if own is None:
            return super().force(finger)
        adr, kind, site, axis_body, axis = own
        d = self.data
        if kind == "force":  # the force through the tip's joint, site frame: what the tip applies
            r = d.site_xmat[site].reshape(3, 3)  # (and its weight and inertia, small)
            f = r @ d.sensordata[adr:adr + 3]
        else:  # touch: a normal force only, taken along the tip's axis
            f = float(d.sensordata[adr]) * (d.xmat[axis_body].reshape(3, 3) @ axis)
        row = self._steps - self._noise_base
        if not 0 <= row < len(self._noise_block):
            self._noise_block = self._rng.normal(0.0, self.noise, (1024, len(self.hand.fingers), 3)).tolist()
            self._noise_base, row = self._steps, 0
        nx, ny, nz = self._noise_block[row][self._finger_index[finger]]
        return (float(f[0]) + nx, float(f[1]) + ny, float(f[2]) + nz)

    def start(self) -> None:
        mujoco.mj_forward(self.model, self.data)
        self._update_dynamics()
        super().start()

    @property
    def _hand_target(self) -> list[float]:
        """The palm's commanded position (task frame), without the follow offset."""
        return [self._ctrl_pos[i] + self._base[i] if i is not None else 0.0 for i in self._palm_by_axis]

    def position(self, finger: str):
        if finger == HAND:
            x, y, z = super().position(finger)
            fx, fy, fz = self.follow
            return (x - fx, y - fy, z - fz)
        s = self._site.get(finger)
        if s is None:
            raise ValueError(f"unknown finger {finger!r}")
        x, y, z = self.data.site_xpos[s].tolist()
        ox, oy, oz = self._origin3
        return (x - ox, y - oy, z - oz)

    def failure_cause(self) -> tuple[str, str] | None:
        """A failure class of the articulated hand and its words, or None: the fingers' targets
        could not be reached together (``out_of_reach``), else a link no sensor sees pushed
        on something (``unseen_contact``), whichever came first."""
        c, u = self.first_conflict, self.first_unseen
        if c is not None and (u is None or c[3] <= u[3]):
            return "out_of_reach", (f"no palm position put every finger's target in reach along {c[0]} "
                                    f"({1000 * c[1]:.0f} mm missing) at {c[3]:.2f} s in {c[2]}")
        if u is not None:
            return "unseen_contact", f"{u[0]} touched something with {u[1]:.1f} N no sensor saw at {u[3]:.2f} s in {u[2]}"
        return None

    def unseen_contacts(self) -> list[dict]:
        """Contacts no sensor saw, by body: scans that found one, largest normal force."""
        return [{"body": b, "scans": int(n), "max_force": round(f, 4)}
                for b, (n, f) in sorted(self.unseen.items(), key=lambda kv: -kv[1][1])]
