"""`MujocoBackend`: the `primdsl.backend.Backend` protocol on a MuJoCo hand rig and scene.

Each axis of a fingertip is a position actuator and a motor on a slide of the rig
(`primdsl.sim.rig`); a command sets their gains and controls when it arrives (p, f and i
modes), ramps and dithers advance in `step`, a finger fixed to the palm is moved by the
arm, and MuJoCo resetting the state or a runaway speed is a
`BackendFault(kind="simulation_unstable")`. docs/models.md ("The rig's backend") gives the
realisation rules in full.
"""
from __future__ import annotations

import math
import os
import sys
import time as _time
from typing import Callable, Sequence

import mujoco
import numpy as np

from primdsl.backend import AXES, HAND, AxisCommand, BackendFault, FingerInfo, Vec3, ramp, resend_command
from primdsl.sim.rig import ACT_RANGE, AXIS_INDEX, RigGains, RigLayout, add_rig
from primdsl.sim.scene import Scene, SimHand, Verdict

_P, _F, _I = 0, 1, 2
_MODE_CODE = {"p": _P, "f": _F, "i": _I}
_MODE_CHAR = "pfi"
TraceHook = Callable[[dict], None]


def _arrival(x: float, dx: float, goal: float | None) -> float:
    """The first period k >= 1 in which ``ramp(x, dx, k, goal)`` is the goal (inf without
    one): `ramp` is monotonic in k, so it is found from an estimate with a few calls of it."""
    if goal is None or not dx:
        return math.inf
    k = (goal - x) / dx
    if not k < 1e15:  # pragma: no cover - a ramp of more than 1e15 periods never arrives
        return math.inf
    k = max(1, int(k))
    while k > 1 and ramp(x, dx, k - 1, goal) == goal:
        k -= 1
    while ramp(x, dx, k, goal) != goal:
        k += 1
    return k


def _arrival_of(r: list) -> float:
    """The period a ramp row of `MujocoBackend._ramps` arrives in (`_arrival`), kept in the row."""
    r[9] = True
    k = r[8] = _arrival(r[0], r[1], r[2])
    return k


class MujocoBackend:
    """A `Backend` on a MuJoCo scene; see the module docstring for the realisation rules."""

    follows_ramps = True

    def __init__(self, scene: Scene, hand: SimHand, seed: int, noise: float | None = None,
                 control_period: float = 0.001, *, gains: RigGains | None = None,
                 view: bool = False, realtime: bool = False, trace: TraceHook | None = None,
                 max_speed: float = 100.0, speed_check_every: int = 8,
                 park_offset: tuple[float, float, float] = (0.0, 0.0, 0.03),
                 time_physics: bool = False) -> None:
        gains = gains or getattr(scene, "rig_gains", None) or RigGains()  # a scene may choose its tips' contact
        spec = self._begin(scene, hand, gains, seed, noise, control_period, trace, park_offset, max_speed,
                           speed_check_every, time_physics)
        self.layout: RigLayout = add_rig(spec, hand, self.origin, tuple(self.palm_home), gains)
        self._compile(spec, time_physics)
        self._setup_channels()
        self._bind_scene()
        self._last_time = float(self.data.time)
        self._init_run_state(view, realtime)

    def _begin(self, scene: Scene, hand: SimHand, gains: RigGains, seed: int, noise: float | None,
               control_period: float, trace: TraceHook | None, park_offset: tuple[float, float, float],
               max_speed: float, speed_check_every: int, time_physics: bool) -> "mujoco.MjSpec":
        """The backend's settings and the scene's frames, and the empty spec the hand goes
        into (a subclass that builds its own hand calls this too)."""
        self.scene, self.hand, self.gains = scene, hand, gains
        self.control_period = float(control_period)
        self.noise = float(noise if noise is not None else getattr(scene, "sensor_noise", 0.01))
        self.trace = trace
        self.park_offset = park_offset
        #: with `time_physics`, wall seconds spent inside mj_step (for overhead ratios)
        self.physics_wall = 0.0
        self._time_physics = time_physics
        self.max_speed, self._check_every = max_speed, max(1, speed_check_every)
        self._rng = np.random.default_rng(seed)
        self.origin = np.asarray(scene.nominal_frame(), dtype=float)
        self.palm_home = np.asarray(scene.palm_home(), dtype=float)
        spec = mujoco.MjSpec()
        spec.modelname = f"{scene.name}_{hand.name}"
        spec.compiler.degree = False  # every angle a scene puts in the spec is in radians
        return spec

    def _bind_scene(self) -> None:
        """Tell the scene which geom is each finger's tip (``finger_tip_geoms``: the rig's
        ``tip_<finger>``, an articulated hand's fingertip), then bind it to the model."""
        self.scene.finger_tip_geoms = dict(self.layout.tip_geoms)
        self.scene.bind(self.model, self.data)

    def _compile(self, spec, time_physics: bool) -> None:
        """Add the scene to a spec that holds the hand, compile it, and split the control
        period into physics steps (a subclass that builds its own hand calls this too)."""
        scene = self.scene
        scene.build(spec)
        spec.option.timestep = scene.timestep
        self.spec = spec
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        nsub = self.control_period / scene.timestep
        if abs(nsub - round(nsub)) > 1e-9 or round(nsub) < 1:
            raise ValueError(f"control period {self.control_period} s must be an integer multiple "
                             f"of the scene's timestep {scene.timestep} s")
        self._nsub = int(round(nsub))
        self._h = float(self.model.opt.timestep)  # what MuJoCo adds to its clock a physics step
        # a scene whose hooks need not see every physics step has them called once a period,
        # around one mj_step call of all the period's steps (MuJoCo's loop, not Python's)
        self._per_step = bool(getattr(scene, "per_step_hooks", True)) and self._nsub > 1
        self._one_step = (self._nsub == 1 or not self._per_step) and not time_physics  # step() calls mj_step itself

    def _init_run_state(self, view: bool, realtime: bool) -> None:
        """What a run keeps from step to step (a subclass that builds its own model calls
        this once the model is compiled and bound)."""
        self.overridden: dict[str, int] = {}
        self.ignored: dict[str, int] = {}
        self.state: str | None = None
        self._t0 = 0.0
        self._now = 0.0  # seconds since start, as of the last step
        self._steps = 0
        # per-finger noise, drawn 1024 steps at a time: the (1024, fingers, 3) block of draws
        # flattened in its own order (no list per row); a step's row starts at row * _noise_row
        self._noise_block: list = []
        self._noise_base = 0  # step number of the block's first row
        self._noise_size = 0  # len(_noise_block)
        self._noise_row = 3 * len(self.hand.fingers)
        self._viewer = self._open_viewer() if view else None
        self._realtime = realtime
        self._wall0 = 0.0
        self._hooks = self._step_hooks()
        self._watched = self.trace is not None or self._viewer is not None

    def _step_hooks(self) -> tuple:
        """What `step` looks up once a run: the scene's hooks, mj_step, model, data, how
        it steps (1: one mj_step, n: one mj_step of n physics steps, 0: `_substeps`), the
        clock's start and how often the speed is checked."""
        how = (1 if self._nsub == 1 else self._nsub) if self._one_step else 0
        return (self.scene.before_step, self.scene.after_step, mujoco.mj_step, self.model, self.data, how,
                self._t0, self._check_every)

    # ----------------------------------------------------------------- setup
    def _setup_channels(self) -> None:
        m, d, lay = self.model, self.data, self.layout
        chans = lay.channels
        nc = len(chans)
        self._nc = nc
        pos_ids = [m.actuator(f"{c.joint}_p").id for c in chans]
        mot_ids = [m.actuator(f"{c.joint}_f").id for c in chans]
        if nc and pos_ids != list(range(pos_ids[0], pos_ids[0] + nc)):
            raise AssertionError("rig position actuators are not contiguous")
        if nc and mot_ids != list(range(pos_ids[0] + nc, pos_ids[0] + 2 * nc)):
            raise AssertionError("rig motor actuators do not follow the position actuators")
        a0 = pos_ids[0] if nc else 0
        self._a0 = a0
        palm_ch = [i for i, c in enumerate(chans) if c.finger is None]
        self._palm_axis_ch = {chans[i].axis: i for i in palm_ch}
        self._na = len(palm_ch)
        qadr = [int(m.jnt_qposadr[m.joint(chans[i].joint).id]) for i in palm_ch]
        self._palm_axes = np.array([AXIS_INDEX[chans[i].axis] for i in palm_ch], dtype=int)
        self._palm_q = np.array(qadr, dtype=int)
        self._kp0 = [float(c.kp) for c in chans]
        self._kv0 = [float(c.kv) for c in chans]
        self._fd = [float(c.force_damping) for c in chans]
        fingers = {f.name: f for f in self.hand.fingers}
        self._base = [0.0] * nc  # task coordinate of the channel's point at zero length
        self._finger_ch: dict[str, dict[str, int]] = {}
        for i, c in enumerate(chans):
            a = AXIS_INDEX[c.axis]
            if c.finger is None:
                self._base[i] = float(self.palm_home[a])
                continue
            f = fingers[c.finger]
            # a tendon's length is the tip's task-frame displacement; a joint's is relative
            self._base[i] = float(self.palm_home[a] + f.home[a])
            self._finger_ch.setdefault(c.finger, {})[c.axis] = i
        self._fixed = {f.name: f for f in self.hand.fingers if not f.axes}
        self._fixed_owner: dict[str, str] = {}  # arm axis -> fixed finger that commanded it
        self._mode = [_P] * nc
        self._K = list(self._kp0)
        self._D = list(self._kv0)
        # channel -> [target, step a period, goal or None, periods since sent, feed-forward,
        #             dither amplitude, dither phase step a period, dither phase,
        #             the period it arrives in (1 until found), whether that is found]
        self._ramps: dict[int, list] = {}
        self._cmds: list = [None] * nc  # channel -> the last command it was given
        self._plain_apply = type(self)._apply is MujocoBackend._apply  # resend may restart a row in place
        self._other_cmds: dict = {}  # (finger, axis) -> the last command of an axis without a channel of its own
        self._finger_index = {f.name: k for k, f in enumerate(self.hand.fingers)}
        self._sensing = {f.name: f.force_sensing for f in self.hand.fingers}
        self._sensor_adr = {}
        for name, sname in self.layout.tip_sensors.items():
            self._sensor_adr[name] = int(m.sensor_adr[m.sensor(sname).id]) + 1  # skip "found"
        self._geom_id = {n: m.geom(g).id for n, g in self.layout.tip_geoms.items()}
        # a sensing finger -> (a view of its force in sensordata, its offset in a row of the noise)
        # (memoryviews: their items are read and written as Python floats, at half numpy's cost)
        self._read = {n: (memoryview(d.sensordata)[adr:adr + 3], 3 * self._finger_index[n])
                      for n, adr in self._sensor_adr.items() if self._sensing.get(n)}
        self._xpos = {n: memoryview(d.geom_xpos[g]) for n, g in self._geom_id.items()}  # a tip's centre, world
        self._gain = m.actuator_gainprm
        self._bias = m.actuator_biasprm
        self._ctrl_pos = d.ctrl[a0:a0 + nc]
        self._ctrl_mot = d.ctrl[a0 + nc:a0 + 2 * nc]
        self._pos_mv, self._mot_mv = memoryview(self._ctrl_pos), memoryview(self._ctrl_mot)  # the same ctrl
        # The rig's position actuators hold their target in their activation (integrator
        # dynamics, `primdsl.sim.rig`): ``act`` is the target, ``ctrl`` its velocity and
        # ``actrange`` a ramp's goal, so that where a control period is one physics step
        # MuJoCo moves a ramp and stops it at its goal (`_int`). A model whose position
        # actuators have no activation (an articulated hand's) holds the target in ctrl;
        # there, with several physics steps a period and for dithers, `step` moves it.
        integ = int(mujoco.mjtDyn.mjDYN_INTEGRATOR)
        if nc and all(int(m.actuator_dyntype[a0 + k]) == integ for k in range(nc)):
            adr = [int(m.actuator_actadr[a0 + k]) for k in range(nc)]
            if adr != list(range(adr[0], adr[0] + nc)):
                raise AssertionError("rig position actuators' activations are not contiguous")
            self._target_mv = memoryview(d.act[adr[0]:adr[0] + nc])
            self._int = self._nsub == 1
        else:
            self._target_mv = self._pos_mv
            self._int = False
        self._actrange = m.actuator_actrange
        # channel -> [period, feed-forward, start, step a period, goal, arrival found, period sent]
        # of a ramp MuJoCo moves: in `period` its feed-forward ends (or its arrival is found)
        self._moving: dict[int, list] = {}
        self._next_event = math.inf
        self._narrow = [False] * nc  # channel -> its actrange is a ramp's, not the wide one
        self._act_len = d.actuator_length[a0:a0 + nc]
        self._sensordata = d.sensordata
        self._geom_xpos = d.geom_xpos
        self._warnings = d.warning.number  # a live view of MuJoCo's warning counters
        self._qvel = d.qvel
        self._nv = int(m.nv)
        self._speed = np.empty(m.nv)  # the speed check's |qvel|
        # (finger, axis) -> (channel, base) of every finger axis with a joint or tendon of its own
        self._route = {(f, a): (i, self._base[i]) for f, chans in self._finger_ch.items() for a, i in chans.items()}
        self._origin3 = tuple(float(v) for v in self.origin)

    def _open_viewer(self):
        if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                     or os.environ.get("WAYLAND_DISPLAY")):
            print("primdsl.sim: no display, running without the viewer", file=sys.stderr)
            return None
        try:
            import mujoco.viewer
            return mujoco.viewer.launch_passive(self.model, self.data)
        except Exception as exc:  # pragma: no cover - depends on the machine
            print(f"primdsl.sim: viewer unavailable ({exc}); running without it", file=sys.stderr)
            return None

    # ------------------------------------------------------------- protocol
    def fingers(self) -> Sequence[FingerInfo]:
        out = []
        for f in self.hand.fingers:
            if not f.used:
                continue
            axes = tuple(a for a in AXES if a in (self.hand.arm_axes if not f.axes else f.axes))
            out.append(FingerInfo(f.name, axes, f.force_sensing, f.max_force,
                                  tip_radius=float(f.tip_size[0]),  # sphere/capsule radius
                                  tip_flat=(f.tip_axis,) if f.tip == "capsule" else ()))  # straight along its axis
        if self.hand.arm_axes:
            out.append(FingerInfo(HAND, tuple(a for a in AXES if a in self.hand.arm_axes), False))
        return out

    def start(self) -> None:
        """Hold every axis in p mode where it is (home unless the scene moved it), park the
        unused fingers, reset the clock."""
        mujoco.mj_forward(self.model, self.data)
        for i in range(self._nc):
            self._apply(i, AxisCommand("p", position=float(self._act_len[i])), 0.0)
        for f in self.hand.fingers:  # park unused fingers: an offset from home on the palm
            if not f.used:
                for axis, i in self._finger_ch.get(f.name, {}).items():
                    self._target_mv[i] = self.park_offset[AXIS_INDEX[axis]]
        self._t0 = float(self.data.time)
        self._last_time = self._t0
        self._now = 0.0
        self._wall0 = _time.perf_counter()
        # looked up once a run: the scene's hooks and mj_step as they are now
        self._hooks = self._step_hooks()
        self._watched = self.trace is not None or self._viewer is not None

    def command(self, finger: str, axis: str, cmd: AxisCommand) -> None:
        route = self._route.get((finger, axis))
        if route is not None:  # the common case: an axis of a moving finger
            self._apply(route[0], cmd, route[1])
            return
        self._other_cmds[(finger, axis)] = cmd
        if finger in self._finger_ch:
            self.ignored[f"{finger}.{axis}"] = self.ignored.get(f"{finger}.{axis}", 0) + 1
            return
        if finger == HAND:
            i = self._palm_axis_ch.get(axis)
            if i is None:
                self.ignored[f"{HAND}.{axis}"] = self.ignored.get(f"{HAND}.{axis}", 0) + 1
                return
            if axis in self._fixed_owner:
                self.overridden[axis] = self.overridden.get(axis, 0) + 1
                return
            self._apply(i, cmd, self._base[i])
            return
        fixed = self._fixed.get(finger)
        if fixed is None:
            raise ValueError(f"unknown finger {finger!r}; the backend drives "
                             f"{[f.name for f in self.fingers()]}")
        i = self._palm_axis_ch.get(axis)
        if i is None or not fixed.used:
            self.ignored[f"{finger}.{axis}"] = self.ignored.get(f"{finger}.{axis}", 0) + 1
            return
        self._fixed_owner[axis] = finger
        self._apply(i, cmd, self._base[i] + fixed.home[AXIS_INDEX[axis]])

    def resend(self, finger: str, axis: str, position: float) -> None:
        """`primdsl.backend.resend_command`: the axis' last command from `position`. On a
        channel whose ramp is still moving (no dither) and whose gains are what `_apply`
        would set now, the same as `_apply` of that command: the ramp starts again from
        `position` (its row here, or the target, goal range and arrival of a ramp MuJoCo
        moves; its rate, feed-forward, the motor's control and the gains are the
        command's already). A subclass with its own `_apply` (the articulated hands, whose
        p gains follow the fingers' effective mass) gets the full command."""
        route = self._route.get((finger, axis))
        if route is None:
            resend_command(self, self._other_cmds[(finger, axis)], finger, axis, position)
            return
        i, base = route
        cmd = self._cmds[i]
        r = self._ramps.get(i)
        if r is not None:
            ff = r[4] if r[1] and not r[5] else None  # arrived or a dither: in full
        else:
            e = self._moving.get(i)
            ff = None if e is None else e[1]
        if (ff is None or not self._plain_apply
                or (self._K[i] != self._kp0[i] or self._D[i] != self._kv0[i] or ff != self._kv0[i] * cmd.velocity
                    if cmd.mode == "p" else
                    self._K[i] != cmd.stiffness or self._D[i] != max(cmd.damping, self._fd[i]))):  # gains since
            self._apply(i, cmd.at(position), base)  # the command again, in full
            return
        x = position - base
        self._target_mv[i] = x
        if r is not None:
            r[0], r[3], r[8], r[9] = x, 0, 1, False
            return
        self._range_to(i, x, e[4])
        s = self._steps
        e[0], e[2], e[5], e[6] = s + 1, x, False, s
        if s + 1 < self._next_event:
            self._next_event = s + 1

    def _apply(self, i: int, cmd: AxisCommand, base: float) -> None:
        mode = cmd.mode
        ramps, target = self._ramps, self._target_mv
        self._cmds[i] = cmd
        if self._moving and i in self._moving:
            del self._moving[i]  # `_next_event` may be early now: `_events` looks again
        if mode == "p":
            code, K, damp = _P, self._kp0[i], self._kv0[i]
            x = cmd.position - base
            target[i] = x
            v = cmd.velocity
            ff = damp * v
            self._mot_mv[i] = ff
        elif mode == "f":
            code, K, damp = _F, 0.0, self._fd[i]
            self._mot_mv[i] = cmd.force
            v = 0.0
        elif mode == "i":
            code, K, D = _I, float(cmd.stiffness), float(cmd.damping)
            damp = max(D, self._fd[i])
            x = cmd.position - base
            target[i] = x
            v = cmd.velocity
            ff = D * v
            self._mot_mv[i] = cmd.force + ff
        else:
            raise ValueError(f"unknown mode {mode!r} (expected p, f or i)")
        if mode != "f" and (v or cmd.dither):
            g = cmd.goal
            dt = self.control_period
            amp = cmd.dither
            dx = v * dt
            goal = None if g is None or not v else g - base
            if self._int and not amp:  # MuJoCo moves it: its velocity in ctrl, stopped at the goal
                if i in ramps:
                    del ramps[i]
                self._pos_mv[i] = v
                if goal is None:
                    self._unbound(i)
                else:
                    self._range_to(i, x, goal)
                    s = self._steps  # its arrival period is found in the period it first moves
                    self._moving[i] = [s + 1, ff, x, dx, goal, False, s]
                    if s + 1 < self._next_event:
                        self._next_event = s + 1
            else:
                if amp:
                    target[i] = x + amp * math.sin(cmd.dither_phase)
                ramps[i] = [x, dx, goal, 0, ff, amp, 2 * math.pi * cmd.dither_frequency * dt, cmd.dither_phase,
                            1, False]  # the arrival period, found when the ramp first moves (a resend may come first)
                if self._int:
                    self._wide(i)
        else:
            if i in ramps:
                del ramps[i]
            if self._int:
                self._wide(i)
        if code != self._mode[i] or K != self._K[i] or damp != self._D[i]:
            a = self._a0 + i
            self._gain[a, 0] = K
            self._bias[a, 1] = -K
            self._bias[a, 2] = -damp
            self._mode[i], self._K[i], self._D[i] = code, K, damp

    def _wide(self, i: int) -> None:
        """A position actuator whose target MuJoCo does not move: no velocity, no goal."""
        self._pos_mv[i] = 0.0
        self._unbound(i)

    def _range_to(self, i: int, x: float, goal: float) -> None:
        """Channel i's target bounded by a ramp from `x` to `goal` (MuJoCo stops it there)."""
        a = self._a0 + i
        self._actrange[a, 0], self._actrange[a, 1] = (x, goal) if goal > x else (goal, x)
        self._narrow[i] = True

    def _unbound(self, i: int) -> None:
        """Channel i's target unbounded again (the wide range), if a ramp had bounded it."""
        if self._narrow[i]:
            a = self._a0 + i
            self._actrange[a, 0], self._actrange[a, 1] = -ACT_RANGE, ACT_RANGE
            self._narrow[i] = False

    def _events(self) -> None:
        """The ramps MuJoCo moves that reach their goal in this period (from the first
        period they move, the arrival period `_arrival` finds, as for a ramp moved here):
        the target is the goal, the velocity and its feed-forward end."""
        s, moving = self._steps, self._moving
        for i, e in list(moving.items()):
            if e[0] > s:
                continue
            if not e[5]:
                e[5] = True
                e[0] = e[6] + _arrival(e[2], e[3], e[4])
                if e[0] > s:
                    continue
            self._mot_mv[i] -= e[1]
            self._pos_mv[i] = 0.0
            self._target_mv[i] = e[4]
            del moving[i]
        self._next_event = min((e[0] for e in moving.values()), default=math.inf)

    def step(self) -> None:
        if self._steps >= self._next_event:
            self._events()
        ramps = self._ramps
        # `AxisCommand.setpoint` for every channel on a ramp or a dither, from the
        # precomputed rows of `_ramps`: before the period `_arrival` finds (in the first
        # period the ramp moves), the ramp's ``start + rate * times`` as `ramp` computes
        # it, from then on its goal
        if ramps:
            pos = self._target_mv
            ended = None
            for i, r in ramps.items():
                n = r[3]
                r[3] = n + 1
                if not n:
                    continue  # the period it was sent in runs at the commanded target
                dx = r[1]
                if not dx:
                    x = r[0]
                elif n < r[8] or not r[9] and n < _arrival_of(r):
                    x = r[0] + dx * n
                else:  # arrived: hold there
                    x = r[0] = r[2]
                    r[1] = 0.0
                    self._mot_mv[i] -= r[4]
                    if not r[5]:
                        ended = [i] if ended is None else [*ended, i]
                if r[5]:
                    x += r[5] * math.sin(r[7] + r[6] * n)
                pos[i] = x
            if ended:
                for i in ended:
                    del ramps[i]
        before, after, mj_step, m, d, nsub, t0, every = self._hooks
        if nsub == 1:
            before(m, d)
            mj_step(m, d)
            after(m, d)
            # MuJoCo's clock, summed as MuJoCo sums it (``time += timestep``): the property
            # read costs more than a tenth of a period's Python; `_check_speed` compares
            t = self._last_time = self._last_time + self._h
        else:
            if nsub:
                before(m, d)
                mj_step(m, d, nsub)
                after(m, d)
            else:
                self._substeps(m, d)
            t = d.time
            if not t > self._last_time:  # MuJoCo resets the state on bad qpos/qvel/qacc
                self._reset_fault(f"after t={self._last_time:.4f} s")
            self._last_time = t
        n = self._steps = self._steps + 1
        self._now = t - t0
        if not n % every:
            self._check_speed(t)
        if self._watched:
            if self.trace is not None:
                self.trace(self.tick_record())
            if self._viewer is not None:
                self._sync_viewer()

    def _substeps(self, m, d) -> None:
        before, after, step = self._hooks[:3]
        if not self._per_step:  # timed, the scene's hooks once a period
            before(m, d)
            t0 = _time.perf_counter()
            step(m, d, self._nsub)
            self.physics_wall += _time.perf_counter() - t0
            after(m, d)
            return
        for _ in range(self._nsub):
            before(m, d)
            if self._time_physics:
                t0 = _time.perf_counter()
                step(m, d)
                self.physics_wall += _time.perf_counter() - t0
            else:
                step(m, d)
            after(m, d)

    def _reset_fault(self, when: str) -> None:
        raise BackendFault(f"MuJoCo reset the simulation {when} (bad accelerations)", kind="simulation_unstable")

    def _check_speed(self, t: float) -> None:
        if self.data.time != t:  # MuJoCo reset the state (its clock went back) since the last check
            self._reset_fault(f"between t={t - self._h * self._check_every:.4f} and {t:.4f} s")
        w = self._warnings  # live counters: bad qpos, qvel, qacc (MuJoCo reset the state)
        if w[3] or w[4] or w[5]:
            raise BackendFault(f"MuJoCo found a bad state (NaN, inf or huge) before "
                               f"t={t:.4f} s and reset it", kind="simulation_unstable")
        if not self._nv:
            return
        top = self.max_speed
        if mujoco.mju_norm(self._qvel) <= top:  # no speed over the norm: one call decides the common case
            return
        vmax = float(np.abs(self._qvel, out=self._speed).max())  # into a buffer: no allocation
        if not vmax <= top:  # also catches NaN
            raise BackendFault(f"speed {vmax:.3g} m/s or rad/s exceeds {self.max_speed} "
                               f"at t={t:.4f} s", kind="simulation_unstable")

    def _sync_viewer(self) -> None:
        if self._steps % max(1, int(round(1 / 60 / self.control_period))) == 0:
            if not self._viewer.is_running():
                self._viewer = None
                return
            self._viewer.sync()
        if self._realtime:
            lag = self.time() - (_time.perf_counter() - self._wall0)
            if lag > 0.002:
                _time.sleep(lag)

    def time(self) -> float:
        return self._now

    def force(self, finger: str) -> Vec3:
        read = self._read.get(finger)
        if read is None:
            if finger == HAND or finger in self._sensing:
                return (0.0, 0.0, 0.0)
            raise ValueError(f"unknown finger {finger!r}")
        view, k = read
        j = (self._steps - self._noise_base) * self._noise_row + k  # >= 0: the block starts at a step gone by
        block = self._noise_block
        if j >= self._noise_size:  # one draw per finger per step, in blocks
            block = self._noise_block = self._rng.normal(0.0, self.noise, (1024, len(self.hand.fingers), 3)).ravel().tolist()
            self._noise_base, self._noise_size, j = self._steps, len(block), k
        fx, fy, fz = view.tolist()
        return (fx + block[j], fy + block[j + 1], fz + block[j + 2])

    def position(self, finger: str) -> Vec3:
        if finger == HAND:
            p = self.palm_home.copy()
            p[self._palm_axes] += self.data.qpos[self._palm_q]
            return tuple(p.tolist())
        xpos = self._xpos.get(finger)
        if xpos is None:
            raise ValueError(f"unknown finger {finger!r}")
        x, y, z = xpos.tolist()
        ox, oy, oz = self._origin3
        return (x - ox, y - oy, z - oz)

    def enter_state(self, name: str) -> None:
        self.state = name

    def stop(self) -> None:
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None

    # ------------------------------------------------------------- extras
    def mode(self, finger: str) -> str:
        """The current mode letters of a finger's axes in x, y, z order ('-' if not offered)."""
        out = []
        for axis in AXES:
            if finger == HAND or finger in self._fixed:
                i = self._palm_axis_ch.get(axis)
            else:
                i = self._finger_ch.get(finger, {}).get(axis)
            out.append("-" if i is None else _MODE_CHAR[self._mode[i]])
        return "".join(out)

    def tick_record(self) -> dict:
        """One trace row: time, state, and per used finger position, force (noisy) and mode."""
        rec: dict = {"t": round(self.time(), 6), "state": self.state}
        for f in self.hand.fingers:
            if f.used:
                rec[f.name] = {"p": [round(v, 6) for v in self.position(f.name)],
                               "f": [round(v, 4) for v in self.force(f.name)],
                               "m": self.mode(f.name)}
        return rec

    def verdict(self) -> Verdict:
        return self.scene.verdict(self.model, self.data)
