"""The interpreter: steps a program against a backend at the backend's control rate.

`Interpreter(program, backend).run()` returns a `RunResult` (it never raises for a failing
task). Each control period it reads the backend (`force`, `position`), decides the state's
guards from those readings alone, sends the setpoints that changed and steps the backend;
the trajectories (ramps, an insertion's dither) are generated here. How a state runs is
in docs/language.md, "What runs: the program"; what a backend that `follows_ramps` is
sent, in docs/api.md, "Write a backend for a real hand".
"""
from __future__ import annotations

import math
import operator
import time as _time
from dataclasses import field, replace
from typing import Callable

from ..records import record
from ..backend import AXES, HAND, AxisCommand, Backend, BackendFault, ramp
from ..lower import program as P
from ..names import AXIS_INDEX
from ..source import Span
from .activities import find_activity

CONTACT_FORCE = 0.1  # N: contact(f) is true above this force magnitude
DEFAULT_TIMEOUT = 10.0  # s, for a state with no trajectory and no timeout of its own


@record(frozen=False, kw_only=False)
class Transition:
    time: float
    source: str
    target: str
    reason: str  # 'done', 'watch', 'timeout', 'exit', 'bound'


@record(frozen=False, kw_only=False)
class RunResult:
    """What happened: the verdict of the program (reached its goal or a failure state)."""

    success: bool
    failure: str | None  # the failure state's name (its class), None on success
    state: str  # the last program state
    span: Span | None  # where in the task file the last state came from
    time: float  # simulated (backend) seconds
    wall: float  # seconds of wall time
    ticks: int
    values: dict[str, float] = field(default_factory=dict)  # sensed values
    results: dict[str, float] = field(default_factory=dict)  # primitive results: 'Search3.gap'
    transitions: list[Transition] = field(default_factory=list)
    search: dict[str, tuple[list[float], list[float]]] = field(default_factory=dict)  # label -> (stroke, force)
    message: str = ""

    def to_dict(self) -> dict:
        return {
            "success": self.success, "failure": self.failure, "state": self.state,
            "where": str(self.span) if self.span else None, "time": self.time, "wall": self.wall,
            "ticks": self.ticks, "values": self.values, "results": self.results, "message": self.message,
            "transitions": [[t.time, t.source, t.target, t.reason] for t in self.transitions],
        }


class _Axis:
    """Run-time state of one commanded axis: the trajectory generator."""

    __slots__ = ("prog", "mode", "start", "goal", "speed", "vel", "delay", "t0", "force", "k", "d", "m", "last",
                 "arrived", "riding", "sent")

    def __init__(self) -> None:
        self.prog = None
        self.mode = "p"
        self.start = 0.0
        self.goal = None
        self.speed = 0.0
        self.vel = 0.0
        self.delay = 0.0
        self.t0 = 0.0
        self.force = 0.0
        self.k = self.d = self.m = 0.0
        self.last = 0.0  # last commanded position (riding included, an activity's offset not)
        self.arrived = True
        self.riding = True
        self.sent = None  # (position, velocity, goal, tick) of the last command, as `last` counts it

    def event(self, t: float) -> float:
        """When this axis' setpoint next changes course (starts or arrives), inf if never."""
        if self.goal is None or self.arrived or self.speed <= 0:
            return math.inf
        t1 = self.t0 + self.delay
        return t1 if t <= t1 else t1 + abs(self.goal - self.start) / self.speed


class Interpreter:
    """Runs one program on one backend. `run()` returns a `RunResult`; it never raises
    for a failing task (timeouts, faults and blow-ups are failures)."""

    def __init__(self, program: P.Program, backend: Backend, *, on_tick: Callable | None = None,
                 max_time: float | None = None, wall_limit: float | None = None, trace_states: bool = True) -> None:
        self.prog = program
        self.be = backend
        self.on_tick = on_tick
        self.max_time = max_time
        self.wall_limit = wall_limit
        self.states = program.names
        self.failures = {f.name for f in program.failures}
        self.values: dict[str, float] = {}
        self.results: dict[str, float] = {}
        self.counters: dict[str, int] = {}
        self.transitions: list[Transition] = []
        self.dt = float(backend.control_period)
        info = {f.name: f for f in backend.fingers()}
        self.tip = {n: f.tip_radius for n, f in info.items()}
        self.flat = {n: f.tip_flat for n, f in info.items()}
        self.fingers = [f for f in program.fingers]
        self.has_hand = HAND in info
        self.axes = {(f, a): _Axis() for f in [*self.fingers, HAND] for a in AXES}
        self._enter_hook = getattr(backend, "enter_state", None)
        self._stop_hook = getattr(backend, "stop", None)
        self._ramps = bool(getattr(backend, "follows_ramps", False))
        # `resend(finger, axis, position)`: the last command again from another position
        # (`primdsl.backend.resend_command`), for a ramp held back a period
        self._resend = getattr(backend, "resend", None) if self._ramps else None
        self._tick = 0  # control periods stepped
        self._entry: dict = {}  # (finger, axis) -> its entry in _active
        self._next = -math.inf  # when a moving axis next starts or arrives
        self._due = -math.inf  # when to send next: -inf while every axis or an activity's are to be sent, else _next
        self.search_log: dict[str, tuple[list[float], list[float]]] = {}
        self._driver: _Driver | None = None  # what activities see of the interpreter
        # this period's readings, read from the backend at most once a period
        self._pcache: dict = {}
        self._fcache: dict = {}
        self._compiled: dict[int, tuple] = {}  # id of an expression -> (it, `compile` of it)
        self._pos = self._reader(self._pcache, backend.position)
        self._force = self._reader(self._fcache, backend.force)

    # ------------------------------------------------------------------ readings
    @staticmethod
    def _reader(cache: dict, read: Callable) -> Callable:
        """`read(who)`, once a period: the cached reading (the loop clears `cache`)."""
        get = cache.get

        def reading(who: str):
            c = get(who)
            if c is None:
                c = cache[who] = read(who)
            return c

        return reading

    def _component(self, func: str, who: str, i: int, scale: float | None = None,
                   against: tuple[Callable[[float, float], bool], float] | None = None) -> Callable[[], float]:
        """One component of this period's reading of `func` (position or force) of `who`,
        times `scale` if given, the cache read inline (one call a guard less); with
        `against` = (test, number), the test of it against the number instead."""
        cache, read = (self._pcache, self.be.position) if func == "position" else (self._fcache, self.be.force)
        get = cache.get
        if against is not None:
            test, v = against
            k = 1.0 if scale is None else scale

            if scale is None:
                def tested() -> bool:
                    c = get(who)
                    if c is None:
                        c = cache[who] = read(who)
                    return test(c[i], v)
            else:
                def tested() -> bool:
                    c = get(who)
                    if c is None:
                        c = cache[who] = read(who)
                    return test(c[i] * k, v)
            return tested
        if scale is None:
            def comp() -> float:
                c = get(who)
                if c is None:
                    c = cache[who] = read(who)
                return c[i]
        else:
            def comp() -> float:
                c = get(who)
                if c is None:
                    c = cache[who] = read(who)
                return c[i] * scale
        return comp

    def _held_component(self, func: str, who: str, i: int, scale: float | None,
                        test: Callable[[float, float], bool], v: float, hold: float) -> Callable[[], bool]:
        """`_component`'s test of one component against a number, held for `hold` s, in
        one closure: the same test, then `held` of `compile_cond`, line for line."""
        cache, read = (self._pcache, self.be.position) if func == "position" else (self._fcache, self.be.force)
        get = cache.get
        since = [None]
        enough = hold - 1e-9
        k = 1.0 if scale is None else scale
        unscaled = scale is None

        def held_component() -> bool:
            c = get(who)
            if c is None:
                c = cache[who] = read(who)
            if test(c[i], v) if unscaled else test(c[i] * k, v):
                t = self.t
                if since[0] is None:
                    since[0] = t
                return t - since[0] >= enough
            since[0] = None
            return False

        return held_component

    def _elapsed_against(self, test: Callable[[float, float], bool], v: float) -> Callable[[], bool]:
        """``elapsed <op> number`` in one closure: the time in the state, as `_measure` has it."""
        def elapsed() -> bool:
            return test(self.t - self.t_enter, v)

        return elapsed

    # ------------------------------------------------------------------ expressions
    def compile(self, e: P.PExpr) -> Callable[[], float]:
        """The expression as a function of the run's readings, made once per expression
        of the program (its functions hold nothing of a state's entry: a state entered
        again evaluates the same ones)."""
        got = self._compiled.get(id(e))
        if got is None:  # kept with the expression, so that its id is not another's later
            got = self._compiled[id(e)] = (e, self._compile_expr(e))
        return got[1]

    def _compile_expr(self, e: P.PExpr) -> Callable[[], float]:
        k = e.kind
        if k == "const":
            v = e.value
            return lambda: v
        if k == "sensed":
            name = e.name
            values = self.values

            def sensed() -> float:
                if name not in values:
                    raise _RunError(f"'{name}' is used before it was sensed", "value_not_sensed")
                return values[name]

            return sensed
        if k == "result":
            key = f"{e.action}.{e.name}"
            results = self.results
            return lambda: results.get(key, 0.0)
        if k == "op":
            fs = [self.compile(a) for a in e.args]
            op = e.op
            if op == "neg":
                f0 = fs[0]
                return lambda: -f0()
            if op == "abs":
                f0 = fs[0]
                return lambda: abs(f0())
            if op in ("sin", "cos"):
                f0, fn = fs[0], (math.sin if op == "sin" else math.cos)
                return lambda: fn(f0())
            a, b = fs
            if op == "+":
                return lambda: a() + b()
            if op == "-":
                return lambda: a() - b()
            if op == "*":
                return lambda: a() * b()
            if op == "/":
                return lambda: _div(a(), b())
            if op == "min":
                return lambda: min(a(), b())
            return lambda: max(a(), b())
        return self._measure(e)

    def _measure(self, e: P.Measure) -> Callable[[], float]:
        func, args = e.func, e.args
        comp = e.component
        idx = AXIS_INDEX.get(comp or "", None)

        def pick(vec_fn: Callable[[], tuple]) -> Callable[[], float]:
            if idx is not None:
                return lambda: vec_fn()[idx]
            return lambda: math.sqrt(sum(x * x for x in vec_fn()))

        if func == "elapsed":
            return lambda: self.t - self.t_enter
        if func == "position":
            who = args[0]
            if idx is not None:
                return self._component("position", who, idx)
            return pick(lambda: self._pos(who))
        if func == "force":
            who = args[0]
            if idx is not None:
                return self._component("force", who, idx)
            return pick(lambda: self._force(who))
        if func == "force_on":
            who, n = args[0], e.normal or (0.0, 0.0, 0.0)
            nx, ny, nz = n
            force = self._force
            along = [i for i, c in enumerate(n) if c]
            if len(along) == 1:  # a face normal along an axis: one component
                return self._component("force", who, along[0], n[along[0]])

            def on() -> float:
                f = force(who)
                return f[0] * nx + f[1] * ny + f[2] * nz

            return on
        if func == "contact":
            who, force = args[0], self._force
            if e.threshold is not None and e.threshold.kind != "const":  # over a force known only now
                over = self.compile(e.threshold)
                return lambda: 1.0 if math.sqrt(sum(x * x for x in force(who))) > over() else 0.0
            c = CONTACT_FORCE if e.threshold is None else e.threshold.value
            limit = math.copysign(c * c, c)

            def contact() -> float:
                fx, fy, fz = force(who)
                return 1.0 if fx * fx + fy * fy + fz * fz > limit else 0.0

            return contact
        if func in ("distance", "width"):
            a, b = args[0], args[1]
            less = (self.tip.get(a, 0.0) + self.tip.get(b, 0.0)) if func == "width" else 0.0
            return lambda: math.dist(self._pos(a), self._pos(b)) - less
        if func == "radius":
            r = self.tip.get(args[0], 0.0)
            return lambda: r
        if func == "round":
            k = 0.0 if args[1] in self.flat.get(args[0], AXES) else 1.0
            return lambda: k
        if func == "moved":
            who = args[0]
            return lambda: math.dist(self._pos(who), self.entry_pos.get(who) or self._pos(who))
        raise _RunError(f"unknown measurement {func}", "program_error")

    def compile_cond(self, c: P.PCond) -> Callable[[], bool]:
        k = c.kind
        if k == "true":
            return lambda: True
        if k == "not":
            f = self.compile_cond(c.item)
            return lambda: not f()
        if k == "all":
            fs = [self.compile_cond(x) for x in c.items]
            if len(fs) == 2:
                f0, f1 = fs
                return lambda: f0() and f1()

            def every() -> bool:
                for f in fs:
                    if not f():
                        return False
                return True

            return every
        if k == "any":
            fs = [self.compile_cond(x) for x in c.items]
            if len(fs) == 2:
                f0, f1 = fs
                return lambda: f0() or f1()

            def some() -> bool:
                for f in fs:
                    if f():
                        return True
                return False

            return some
        if k == "arrived":
            # evaluated after the state's axes are set up: only those still on their way count
            keys = [(f, a) for f in (c.fingers or [*self.fingers, HAND]) for a in AXES]
            moving = [ax for ax in (self.axes[key] for key in keys) if not ax.arrived]
            if len(moving) == 1:
                ax0 = moving[0]
                return lambda: ax0.arrived

            def arrived() -> bool:
                for ax in moving:
                    if not ax.arrived:
                        return False
                return True

            return arrived
        if k == "compare":
            a = self.compile(c.left)
            one = _one_component(c.left)
            if c.right.kind == "const" and one is not None and c.hold > 0:  # ... held for a while: one closure
                return self._held_component(*one, _OPERATOR[c.op], c.right.value, c.hold)
            if c.right.kind == "const" and one is not None:  # the commonest: one reading's component against a number
                raw = self._component(*one, against=(_OPERATOR[c.op], c.right.value))
            elif c.right.kind == "const" and c.left.kind == "measure" and c.left.func == "elapsed":
                raw = self._elapsed_against(_OPERATOR[c.op], c.right.value)
            elif c.right.kind == "const":  # a reading against a number
                raw = _AGAINST[c.op](a, c.right.value)
            else:
                b = self.compile(c.right)
                test = _COMPARE[c.op]
                raw = lambda: test(a(), b())  # noqa: E731
        elif c.expr.kind == "result":
            key, results = f"{c.expr.action}.{c.expr.name}", self.results
            raw = lambda: results.get(key, 0.0) > 0.5  # noqa: E731
        else:
            e = self.compile(c.expr)
            raw = lambda: e() > 0.5  # noqa: E731
        hold = c.hold
        if hold <= 0:
            return raw
        since = [None]
        enough = hold - 1e-9

        def held() -> bool:
            if raw():
                t = self.t
                if since[0] is None:
                    since[0] = t
                return t - since[0] >= enough
            since[0] = None
            return False

        return held

    def guard(self, c: P.PCond | str, ns: dict | None = None) -> Callable[[], bool]:
        """`compile_cond(c)` as one function: its `and`, `or` and `not`, its tests of one
        reading's component, of `elapsed` or of a result against a number and a single
        `arrived` written out as one Python expression (`_expr_of`: the period's cached
        reading read inline), the rest called as `compile_cond` makes it; the same tests
        in the same order, with the same short cuts. `c` may be such an expression of the
        names in `ns` already."""
        if ns is None:
            ns = {}
        expr = c if isinstance(c, str) else self._expr_of(c, ns)
        if expr.startswith("f") and expr.endswith("()") and expr[1:-2].isdigit():
            return ns[expr[:-2]]
        return eval(_code(f"lambda: {expr}", "eval"), ns)  # noqa: S307 - an expression of names in `ns`, made here

    def _expr_of(self, c: P.PCond, ns: dict) -> str:
        def name(value) -> str:
            key = f"f{len(ns)}" if callable(value) and not isinstance(value, (_Axis, Interpreter)) else f"v{len(ns)}"
            ns[key] = value
            return key

        k = c.kind
        if k == "true":
            return "True"
        if k == "not":
            return f"(not {self._expr_of(c.item, ns)})"
        if k in ("all", "any"):
            if not c.items:
                return "True" if k == "all" else "False"
            return "(" + (" and " if k == "all" else " or ").join(self._expr_of(x, ns) for x in c.items) + ")"
        if k == "arrived" or c.hold <= 0:
            if k == "arrived":
                keys = [(f, a) for f in (c.fingers or [*self.fingers, HAND]) for a in AXES]
                moving = [ax for ax in (self.axes[key] for key in keys) if not ax.arrived]
                if len(moving) == 1:
                    return f"{name(moving[0])}.arrived"
            elif k == "compare" and c.right.kind == "const" and c.op in _OPERATOR:
                op, v = c.op, c.right.value  # the operator's text is Python's
                one = _one_component(c.left)
                if one is not None:
                    func, who, i, scale = one
                    cache, read = (self._pcache, self.be.position) if func == "position" else (self._fcache, self.be.force)

                    def miss(who: str, cache: dict = cache, read: Callable = read):
                        c = cache[who] = read(who)
                        return c

                    reading = f"({name(cache.get)}({name(who)}) or {name(miss)}({name(who)}))[{int(i)}]"
                    if scale is not None:
                        reading = f"{reading} * {name(scale)}"
                    return f"({reading} {op} {name(v)})"
                if c.left.kind == "measure" and c.left.func == "elapsed":
                    return f"({name(self)}.t - {name(self)}.t_enter {op} {name(v)})"
            elif k == "truth" and c.expr.kind == "result":
                key = f"{c.expr.action}.{c.expr.name}"
                return f"({name(self.results.get)}({name(key)}, 0.0) > 0.5)"
        return f"{name(self.compile_cond(c))}()"

    # ------------------------------------------------------------------ states
    def enter(self, name: str) -> None:
        st = self.states[name]
        self.cur = st
        self.t_enter = self.t
        self.entry_pos = {w: self._pos(w) for w in [*self.fingers] + ([HAND] if self.has_hand else [])}
        if self._enter_hook:
            self._enter_hook(name)
        for s in st.senses:
            if s.at == "start":
                self.values[s.name] = self.compile(s.value)()
        self._setup_axes(st)
        ns: dict = {}  # the state's guards as expressions of the names in it (`guard`)
        self._watch_expr = [(g, self._expr_of(g.cond, ns)) for g in st.guards if g.kind == "watch"]
        self._done_expr = self._expr_of(st.done, ns)
        self._guard_ns = ns
        self.watch = [(g, self.guard(expr, ns)) for g, expr in self._watch_expr]
        self.exits = [(g, self.guard(g.cond)) for g in st.guards if g.kind == "exit"]
        self.done = self.guard(self._done_expr, ns)
        self.acts = [self._start_activity(a) for a in st.activities]
        longest = max((ax.delay + abs((ax.goal or ax.start) - ax.start) / ax.speed for ax in self.axes.values()
                       if ax.goal is not None and ax.speed > 0), default=None)
        self.deadline = self.t + (st.timeout if st.timeout is not None else (2 * longest + 2.0 if longest is not None else DEFAULT_TIMEOUT))
        self._decide_now = self._decider()

    def _start_activity(self, a: P.Activity):
        kind = find_activity(a.kind)
        if isinstance(kind, str):  # the compiler reports it (K009); a program built by hand may still have one
            raise _RunError(f"{a.action}: no run-time activity '{a.kind}': {kind}", "program_error")
        if self._driver is None:
            self._driver = _Driver(self)
        if a.settings:  # settings of the hand (a tip's radius), known now
            a = replace(a, params={**a.params, **{n: float(self.compile(e)()) for n, e in a.settings.items()}})
        return kind.start(self._driver, a)

    def _setup_axes(self, st: P.PState) -> None:
        for ax in self.axes.values():  # where the backend has got to on a ramp
            ax.last = self._held(ax)
        for f in self.fingers:
            row = st.fingers.get(f, {})
            for a in AXES:
                self._setup_axis(self.axes[(f, a)], row.get(a), self._pos(f)[AXIS_INDEX[a]])
        hand = st.hand or {}
        self.hand_moving = bool(hand)
        if self.has_hand:
            hp = self._pos(HAND)
            for a in AXES:
                self._setup_axis(self.axes[(HAND, a)], hand.get(a), hp[AXIS_INDEX[a]])
        for (f, a), ax in self.axes.items():
            ax.riding = self.hand_moving and f != HAND
        self._send_all = True
        self._due = -math.inf
        self._hand_off = [0.0, 0.0, 0.0]
        self._hand_vel = [0.0, 0.0, 0.0]

    def _refresh_active(self) -> None:
        """The axes whose setpoint moves, the hand's first, and when one of them next starts
        or arrives (recomputed then)."""
        dithers = self._dither
        axes = self.axes
        hand = [(HAND, i, a, ax) for i, a in enumerate(AXES) for ax in (axes[(HAND, a)],)
                if self.has_hand and (not ax.arrived or ax.vel)]
        self._active = hand + [
            (f, i, a, ax) for f in self.fingers for i, a in enumerate(AXES)
            for ax in (axes[(f, a)],)
            if ax.mode != "f" and (not ax.arrived or ax.vel or ax.riding or (f, a) in dithers)
        ]
        if not self._active:
            self._next = math.inf
        elif self._ramps:
            t = self.t
            self._next = min(ax.event(t) for _, _, _, ax in self._active)
        else:
            self._next = -math.inf  # the backend holds what it gets: send them every period
        self._entry = {(e[0], e[2]): e for e in self._active}

    def _setup_axis(self, ax: _Axis, prog: P.AxisProgram | None, measured: float) -> None:
        prog = prog or P.AxisProgram(mode="p")
        # from p, go on from the last setpoint (no sag); from f or i, from where the tip is
        # (an impedance axis pushing with a force sits away from its target)
        start = ax.last if ax.mode == "p" and ax.prog is not None else measured
        ax.prog = prog
        ax.mode = prog.mode
        ax.start = start
        ax.t0 = self.t
        ax.delay = prog.delay
        ax.goal = None
        ax.vel = 0.0
        ax.speed = 0.0
        ax.arrived = True
        if prog.target is not None:
            v = self.compile(prog.target)()
            ax.goal = start + v if prog.relative else v
            ax.speed = abs(self.compile(prog.speed)()) if prog.speed is not None else 0.0
            ax.arrived = ax.speed <= 0 or ax.goal == start
            if ax.speed <= 0:
                ax.start = ax.goal
        elif prog.velocity is not None:
            ax.vel = self.compile(prog.velocity)()
            ax.arrived = False
        ax.force = self.compile(prog.force)() if prog.force is not None else 0.0
        ax.k = prog.stiffness or 0.0
        ax.d = prog.damping or 0.0
        ax.m = prog.mass or 0.0
        ax.last = ax.start

    def _setpoint(self, ax: _Axis, t: float) -> tuple[float, float]:
        """(position, velocity) of a p/i axis at time t."""
        if ax.goal is not None:
            if ax.speed <= 0:
                return ax.goal, 0.0
            run = t - ax.t0 - ax.delay
            if run <= 0:
                return ax.start, 0.0
            span = ax.goal - ax.start
            s = ax.speed * run
            if s >= abs(span):
                ax.arrived = True
                return ax.goal, 0.0
            sign = 1.0 if span > 0 else -1.0
            return ax.start + sign * s, sign * ax.speed
        if ax.vel:
            return ax.start + ax.vel * (t - ax.t0), ax.vel
        return ax.start, 0.0

    def _held(self, ax: _Axis) -> float:
        """The setpoint the backend held in the last period (riding included)."""
        s = ax.sent
        if s is None or not self._ramps:
            return ax.last
        x, v, g, n = s
        k = self._tick - 1 - n
        if not v or k <= 0:
            return x
        return ramp(x, v * k, self.dt, g)

    def _command_all(self) -> None:
        """Send this period's setpoints: every axis on entering a state; then, to a backend
        that follows ramps, the moving axes when one starts or arrives and an activity's
        axes every period; to one that does not, the moving axes every period."""
        t = self.t
        if self._send_all:
            self._send_all = False
            for f in self.fingers:
                for a in AXES:
                    ax = self.axes[(f, a)]
                    if ax.mode == "f":
                        self.be.command(f, a, AxisCommand("f", force=ax.force))
            every = [(HAND, i, a, self.axes[(HAND, a)]) for i, a in enumerate(AXES)] if self.has_hand else []
            every += [(f, i, a, self.axes[(f, a)]) for f in self.fingers for i, a in enumerate(AXES)
                      if self.axes[(f, a)].mode != "f"]
            self._send(every, t)
            self._refresh_active()
        elif t >= self._next:
            self._send(self._active, t)  # the arriving ones included: they get their goal
            if self._dirty:
                self._send_dirty(t, self._entry)  # an activity's axes that are not among them
            self._refresh_active()
        elif self._dirty:  # an activity changed an axis (a paused push, a lift force)
            if self.hand_moving:
                self._hand_offsets(t)
            self._send_dirty(t)
        if self._dirty:
            self._dirty.clear()
        self._due = self._next

    def _send_dirty(self, t: float, sent: dict | None = None) -> None:
        """Command the axes an activity changed (those not in `sent`): an f axis its force,
        the others their setpoint."""
        axes, entry = self.axes, self._entry
        todo = None  # the p/i axes, sent after every f axis
        dirty = self._dirty
        for key in dirty:
            if sent is not None and key in sent:
                continue
            ax = axes[key]
            if ax.mode == "f":
                self.be.command(key[0], key[1], AxisCommand("f", force=ax.force))
            else:
                e = entry.get(key) or (key[0], AXIS_INDEX[key[1]], key[1], ax)
                todo = [e] if todo is None else [*todo, e]
        if todo is not None:
            self._send(todo, t, dirty if self._resend is not None else None)

    def _hand_offsets(self, t: float) -> None:
        for i, a in enumerate(AXES):
            ax = self.axes[(HAND, a)]
            x, v = self._setpoint(ax, t)
            self._hand_off[i], self._hand_vel[i] = x - ax.start, v

    def _send(self, entries: list, t: float, held: dict | None = None) -> None:
        """Command the p/i axes of `entries` (hand axes first: fingers ride on them); a
        finger axis that `held` marks as only held back, with no dither and the velocity
        and goal of its last command, through the backend's `resend`."""
        command = self.be.command
        setpoint = self._setpoint
        dithers = self._dither
        hand_off, hand_vel = self._hand_off, self._hand_vel
        tick, ramps = self._tick, self._ramps
        for f, i, a, ax in entries:
            goal = ax.goal
            if goal is None:  # hold or a guarded move
                if ax.vel:
                    v = ax.vel
                    x = ax.start + v * (t - ax.t0)
                else:
                    x, v = ax.start, 0.0
                g = None
            else:
                x, v = setpoint(ax, t)
                g = goal if v else None
            if f == HAND:
                hand_off[i], hand_vel[i] = x - ax.start, v
                ax.last = x
                ax.sent = (x, v, g, tick)
                command(HAND, a, AxisCommand("p", position=x, velocity=v, goal=g))
                continue
            if ax.riding:
                x += hand_off[i]
                v += hand_vel[i]
                g = None  # the sum changes course when either arrives: sent again then
            if held is not None and held.get((f, a)) and not (dithers and (f, a) in dithers):
                s = ax.sent
                if s is not None and s[1] == v and s[2] == g:  # the same command from another position
                    ax.last = x
                    ax.sent = (x, v, g, tick)
                    self._resend(f, a, x)
                    continue
            ax.last = x
            ax.sent = (x, v, g, tick)
            dither = dithers.get((f, a)) if dithers else None
            if dither is None:
                if ax.mode == "p":
                    command(f, a, AxisCommand("p", x, v, goal=g))
                else:
                    command(f, a, AxisCommand("i", x, v, ax.force, ax.k, ax.d, ax.m, g))
                continue
            amp, freq, t0 = dither
            phase = 2 * math.pi * freq * (t - t0)
            if ramps:
                wave = {"dither": amp, "dither_frequency": freq, "dither_phase": phase}
            else:  # the backend holds what it gets: the dither is sent period by period
                wave = {}
                extra = amp * math.sin(phase)
                x += extra
                g = None if g is None else g + extra
            if ax.mode == "p":
                command(f, a, AxisCommand("p", position=x, velocity=v, goal=g, **wave))
            else:
                command(f, a, AxisCommand("i", position=x, velocity=v, force=ax.force, stiffness=ax.k,
                                          damping=ax.d, mass=ax.m, goal=g, **wave))

    def _leave(self, guard: P.PGuard | None, target: str, reason: str, *, sensed: bool = False) -> str:
        """Take an edge: count bounded loops and sense `at end` (unless `sensed` already)."""
        if guard is not None and guard.bound is not None:
            key = guard.counter or f"{self.cur.name}->{target}"
            n = self.counters.get(key, 0) + 1
            self.counters[key] = n
            if n > guard.bound:
                for r in guard.results:
                    self.results[f"{r.action}.{r.name}"] = r.value
                target, reason = guard.on_exceed or "loop_bound_exceeded", "bound"
        if target not in self.failures and not sensed:
            for s in self.cur.senses:
                if s.at == "end":
                    self.values[s.name] = self.compile(s.value)()
        self.transitions.append(Transition(self.t, self.cur.name, target, reason))
        return target

    def _finish_activities(self) -> None:
        for act in self.acts:
            act.finish()
        self.acts = []

    # ------------------------------------------------------------------ the loop
    def run(self) -> RunResult:
        wall0 = _time.perf_counter()
        ticks = 0
        failure: str | None = None
        message = ""
        self._pcache.clear()
        self._fcache.clear()
        self._dither: dict = {}  # (finger, axis) -> (amplitude, frequency, t0): an insertion's up and down
        self._dirty: dict = {}  # axes to send again this period -> only held back (a paused ramp)
        try:
            self.be.start()
            self.t = self.be.time()
            self.enter(self.prog.initial)
            pcache, fcache = self._pcache, self._fcache
            clear_p, clear_f = pcache.clear, fcache.clear
            be_time, be_step = self.be.time, self.be.step
            command_all = self._command_all
            on_tick, wall_limit, max_time = self.on_tick, self.wall_limit, self.max_time
            while True:
                if pcache:
                    clear_p()
                if fcache:
                    clear_f()
                t = self.t = be_time()
                for act in self.acts:
                    act.tick()
                nxt = self._decide_now(t)
                if nxt is not None:
                    hops = 0
                    while nxt is not None:
                        hops += 1
                        if hops > 64:
                            failure, message = "zero_time_loop", f"states follow each other without time passing, at {nxt}"
                            raise _Stop()
                        if nxt == self.prog.goal or nxt in self.failures:
                            self._finish_activities()
                            if nxt != self.prog.goal:
                                failure = nxt
                            raise _Stop()
                        self._finish_activities()
                        self.enter(nxt)
                        nxt = self._decide(fresh=True)
                if t >= self._due:  # every axis, an activity's or a moving one's event (see `_due`)
                    command_all()
                if on_tick is not None:
                    on_tick(self)
                be_step()
                ticks += 1
                self._tick = ticks
                if not ticks & 255:
                    if wall_limit is not None and _time.perf_counter() - wall0 > wall_limit:
                        failure, message = "wall_limit", f"the run took more than {wall_limit:g} s of wall time"
                        raise _Stop()
                    if max_time is not None and self.t > max_time:
                        failure, message = "time_limit", f"the run took more than {max_time:g} s of simulated time"
                        raise _Stop()
        except _Stop:
            pass
        except BackendFault as exc:
            failure, message = exc.kind, str(exc)
        except _RunError as exc:
            failure, message = exc.kind, str(exc)
        finally:
            if self._stop_hook:
                try:
                    self._stop_hook()
                except Exception:  # pragma: no cover - a backend's own cleanup
                    pass
        state = getattr(self, "cur", None)
        return RunResult(
            success=failure is None, failure=failure, state=state.name if state else "",
            span=state.span if state else None, time=self.be.time(), wall=_time.perf_counter() - wall0, ticks=ticks,
            values=dict(self.values), results=dict(self.results), transitions=self.transitions,
            search=self.search_log, message=message,
        )

    def _decide(self, fresh: bool = False) -> str | None:
        """The next state, or None to stay."""
        for g, cond in self.watch:
            if cond():
                return self._leave(g, g.target, "watch")
        if self.t > self.deadline + 1e-9:
            return self._leave(None, self.cur.timeout_target, "timeout")
        if fresh and self.cur.role != "transition" and self.acts:
            return None
        if self.done():
            return self._finish_state()
        return None

    def _decider(self) -> Callable[[float], str | None]:
        """`_decide` of the state just entered, for the loop: one function made from the
        state's guard expressions (`_expr_of`), its deadline and done test, `t` the
        period's time; the same tests in the same order, sharing the names (a hold's
        start) with `watch` and `done`."""
        ns = dict(self._guard_ns)
        ns.update(_leave=self._leave, _finish=self._finish_state, _limit=self.deadline + 1e-9,
                  _target=self.cur.timeout_target)
        lines = ["def decide(t):"]
        for k, (g, expr) in enumerate(self._watch_expr):
            ns[f"_g{k}"] = g
            lines += [f"    if {expr}:", f"        return _leave(_g{k}, _g{k}.target, 'watch')"]
        lines += ["    if t > _limit:", "        return _leave(None, _target, 'timeout')",
                  f"    if {self._done_expr}:", "        return _finish()", "    return None"]
        exec(_code("\n".join(lines), "exec"), ns)  # noqa: S102 - source made here from the state's guards
        return ns["decide"]

    def _finish_state(self) -> str:
        """The state is done: end its activities, sense `at end`, take the first exit that holds."""
        for act in self.acts:
            act.finish()
        self.acts = []
        # senses at end first, so exits can use them
        for s in self.cur.senses:
            if s.at == "end":
                self.values[s.name] = self.compile(s.value)()
        for g, cond in self.exits:
            if cond():
                return self._leave(g, g.target, "exit", sensed=True)
        return self._leave(None, "no_way_out", "exit", sensed=True)


class _Driver:
    """The `AxisDriver` the interpreter offers its activities (`primdsl.runtime.activities`)."""

    __slots__ = ("_it", "_axes", "position", "force", "dt")

    def __init__(self, it: Interpreter) -> None:
        self._it = it
        self._axes = it.axes
        self.position = it._pos  # the interpreter's cached readings, as they are
        self.force = it._force
        self.dt = it.dt

    @property
    def t(self) -> float:
        return self._it.t

    def commanded_force(self, finger: str, axis: str) -> float:
        return self._axes[(finger, axis)].force

    def arrived(self, finger: str, axis: str) -> bool:
        return self._axes[(finger, axis)].arrived

    def hold_back(self, finger: str, axis: str) -> None:
        it = self._it
        it.axes[(finger, axis)].t0 += it.dt
        it._dirty.setdefault((finger, axis), True)
        it._due = -math.inf

    def set_force(self, finger: str, axis: str, force: float) -> None:
        ax = self._axes[(finger, axis)]
        if force != ax.force:
            ax.force = force
            self._it._dirty[(finger, axis)] = False
            self._it._due = -math.inf

    def dither(self, finger: str, axis: str, amplitude: float, frequency: float, t0: float) -> None:
        self._it._dither[(finger, axis)] = (amplitude, frequency, t0)

    def stop_dither(self, finger: str, axis: str) -> None:
        self._it._dither.pop((finger, axis), None)

    def set_result(self, action: str, name: str, value: float) -> None:
        self._it.results[f"{action}.{name}"] = value

    def log_search(self, action: str, stroke: list[float], force: list[float]) -> None:
        self._it.search_log[action] = (stroke, force)


class _Stop(Exception):
    pass


class _RunError(Exception):
    def __init__(self, message: str, kind: str) -> None:
        super().__init__(message)
        self.kind = kind


_CODE: dict[tuple[str, str], object] = {}


def _code(source: str, mode: str):
    """`compile(source)`, once per process for each source: a state's guards make the
    same source at every visit and in every trial (names, not values), and compiling
    costs 30-60 us where running the compiled code costs a tenth of a microsecond."""
    key = (source, mode)
    code = _CODE.get(key)
    if code is None:
        if len(_CODE) > 4096:  # pragma: no cover - thousands of distinct guards
            _CODE.clear()
        code = _CODE[key] = compile(source, "<primdsl guard>", mode)
    return code


def _div(a: float, b: float) -> float:
    return a / b if b else math.copysign(math.inf, a) if a else math.nan


_COMPARE = {
    ">": lambda a, b: a > b, ">=": lambda a, b: a >= b, "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b, "==": lambda a, b: a == b, "!=": lambda a, b: a != b,
}
#: op -> (reading, number) -> the test of the reading against the number
_AGAINST: dict[str, Callable[[Callable[[], float], float], Callable[[], bool]]] = {
    ">": lambda a, v: lambda: a() > v, ">=": lambda a, v: lambda: a() >= v,
    "<": lambda a, v: lambda: a() < v, "<=": lambda a, v: lambda: a() <= v,
    "==": lambda a, v: lambda: a() == v, "!=": lambda a, v: lambda: a() != v,
}


_OPERATOR: dict[str, Callable[[float, float], bool]] = {
    ">": operator.gt, ">=": operator.ge, "<": operator.lt, "<=": operator.le, "==": operator.eq, "!=": operator.ne,
}


def _one_component(e: P.PExpr) -> tuple[str, str, int, float | None] | None:
    """(func, who, index, scale) when `e` is one component of a position or force reading
    (``force(f).z``, ``force(f, face)`` on a face normal along an axis), else None."""
    if e.kind != "measure":
        return None
    if e.func in ("position", "force") and e.component in AXIS_INDEX:
        return e.func, e.args[0], AXIS_INDEX[e.component], None
    if e.func == "force_on":
        n = e.normal or (0.0, 0.0, 0.0)
        along = [i for i, c in enumerate(n) if c]
        if len(along) == 1:
            return "force", e.args[0], along[0], n[along[0]]
    return None


def run_program(program: P.Program, backend: Backend, **kw) -> RunResult:
    """Run `program` on `backend` to its goal or a failure."""
    return Interpreter(program, backend, **kw).run()
