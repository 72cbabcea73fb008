"""A checked task -> its program: the state machine the interpreter runs (`lower_task`).

Each action state becomes its grasp acquisition, the state itself, its steps and (for
Insert) a retry state; each transition its steps. After `lower_task`: every program
state gives every finger axis one mode; every state has a timeout; every loop edge
carries a bound; every failure is a named `PFailure`. The program states and what
holds between them: docs/language.md, "What runs: the program".
"""
from __future__ import annotations

import gc
from dataclasses import field

from ..records import record
from .. import ir
from ..passes.choice import choose_alternative
from ..diagnostics import Diagnostic, Sink, sort_key
from ..passes.scope import ENV, HAND, Scope
from . import program as P
from .claims import AXES, Claim, GraspInfo, Lowered, _scaled, lower_action, merge
from ..passes.values import Folder, unit_scale
from ..names import AXIS_INDEX
from .lowerer import Lowerer

DEFAULT_SPEED = 0.02  # m/s when a motion gives none
DEFAULT_TOUCH = 0.2  # N: the force that ends a touch with no 'until'
IMPLICIT_FAILURES = {
    "timeout": "a state ran out of time",
    "no_way_out": "a state finished and no transition out of it applied",
    "loop_bound_exceeded": "a loop ran more often than its bound allows",
    "insert_failed": "the insertion kept meeting too much force",
    "backend_fault": "the hand reported a fault",
}


@record(frozen=False, kw_only=False)
class StateLowering:
    state: ir.State
    alternative: int
    actions: list[ir.PrimitiveAction]
    claims: dict[tuple[str, str], Claim]
    done: list[P.PCond]
    activities: list[P.Activity]
    grasps: list[GraspInfo]
    names: list[str] = field(default_factory=list)  # its program states, in order


class _Assembler:
    def __init__(self, scope: Scope, sink: Sink, rigid: frozenset[str] = frozenset()) -> None:
        self.rigid = rigid  # task fingers the hand holds rigid on its palm (their grasps close one-sided)
        self.scope = scope
        self.task = scope.task
        self.sink = sink
        self.folder = Folder(scope, sink)
        self.low = Lowerer(scope, self.folder, sink)
        self.fingers = list(scope.fingers)
        self.states: list[P.PState] = []
        self.lowered: dict[str, StateLowering] = {}
        self.failures: dict[str, P.PFailure] = {
            f.name: P.PFailure(name=f.name, description=f.description, span=f.span) for f in self.task.failures
        }
        self.used_failures: set[str] = set()
        # transitions by the state they leave and the one they enter (looked up per state)
        self.out_of: dict[str, list[ir.Transition]] = {}
        self.into: dict[str, list[ir.Transition]] = {}
        for t in self.task.transitions:
            self.out_of.setdefault(t.source, []).append(t)
            self.into.setdefault(t.target, []).append(t)

    # ------------------------------------------------------------------ helpers
    def fail(self, name: str) -> str:
        if name not in self.failures:
            self.failures[name] = P.PFailure(name=name, description=IMPLICIT_FAILURES.get(name, name.replace("_", " ")))
        return name

    def target_name(self, name: str, body_steps: dict[str, str]) -> str:
        """A guard's target: a step of this body, a state's entry, or a failure."""
        if name in body_steps:
            return body_steps[name]
        if name in self.scope.states:
            return self.entry(name, None)
        return self.fail(name)

    def seconds(self, e: ir.Expr | None) -> float | None:
        if e is None:
            return None
        v = self.folder.fold(e)
        return v if isinstance(v, float) else None

    # ------------------------------------------------------------------ action states
    def lower_states(self) -> None:
        last_face: dict[str, str] = {}
        for s in self.task.states:
            if s.isolation is None:
                self.lowered[s.name] = StateLowering(s, 0, [], {}, [], [], [])
                continue
            idx, _ = choose_alternative(s)
            alt = s.isolation.alternatives[idx]
            parts: list[Lowered] = [lower_action(a, s, self.scope, self.low, self.sink, last_face) for a in alt.actions]
            claims = merge(parts, self.sink, s.span)
            self._apply_spec(s, claims)
            self.lowered[s.name] = StateLowering(
                s, idx, list(alt.actions), claims,
                [c for p in parts for c in p.done],
                [x for p in parts for x in p.activities],
                [p.grasp for p in parts if p.grasp is not None],
            )

    def _apply_spec(self, s: ir.State, claims: dict[tuple[str, str], Claim]) -> None:
        for row in s.spec:
            for ax in row.axes:
                prog: P.AxisProgram
                if ax.mode == "f":
                    prog = P.AxisProgram(mode="f", force=self.low.expr(ax.value), source="spec", override=True, span=ax.span)
                elif ax.mode == "p":
                    prog = P.AxisProgram(mode="p", target=self.low.expr(ax.value) if ax.value is not None else None,
                                         source="spec", override=True, span=ax.span)
                else:
                    vals = {a.name: a.value for a in ax.params}

                    def num(n: str) -> float | None:
                        if n not in vals:
                            return None
                        v = self.folder.fold(vals[n])
                        if not isinstance(v, float):
                            self.sink.error("M010", f"'{n}' of {row.finger}'s {ax.axis} axis must be known when the "
                                            "program is compiled; it depends on a value sensed while running",
                                            vals[n].span or ax.span, help="use numbers, parameters and arithmetic on them")
                            return None
                        return v

                    prog = P.AxisProgram(mode="i", stiffness=num("stiffness") or 0.0, damping=num("damping") or 0.0,
                                         mass=num("mass") or 0.0,
                                         force=self.low.expr(vals["force"]) if "force" in vals else P.Const(value=0.0),
                                         target=self.low.expr(vals["target"]) if "target" in vals else None,
                                         source="spec", override=True, span=ax.span)
                claims[(row.finger, ax.axis)] = Claim(prog, True, "spec")

    def axes_of(self, claims: dict[tuple[str, str], Claim], *, settle: bool) -> dict[str, dict[str, P.AxisProgram]]:
        """Every finger axis with one program; `settle` turns trajectories into holds."""
        out: dict[str, dict[str, P.AxisProgram]] = {}
        for f in self.fingers:
            row = {}
            for ax in AXES:
                c = claims.get((f, ax))
                prog = c.prog if c else P.AxisProgram(mode="p", source="hold")
                if settle and (prog.target is not None and prog.mode == "p" or prog.velocity is not None or prog.relative):
                    prog = P.AxisProgram(mode=prog.mode, stiffness=prog.stiffness, damping=prog.damping, mass=prog.mass,
                                         force=prog.force, source=prog.source, override=prog.override, span=prog.span)
                elif settle and prog.mode == "i" and prog.target is not None:
                    prog = P.AxisProgram(mode="i", stiffness=prog.stiffness, damping=prog.damping, mass=prog.mass,
                                         force=prog.force, source=prog.source, override=prog.override, span=prog.span)
                row[ax] = prog
            out[f] = row
        return out

    # ------------------------------------------------------------------ motions
    def motion_claims(self, m, hand: dict[str, P.AxisProgram], claims: dict[tuple[str, str], P.AxisProgram],
                      until: list[P.PCond]) -> None:
        src = _motion_text(m)
        speed = self.low.expr(m.speed) if getattr(m, "speed", None) is not None else P.Const(value=DEFAULT_SPEED)
        target_of = (lambda ax: hand.__setitem__(ax[0], ax[1])) if m.who == HAND else (lambda ax: claims.__setitem__((m.who, ax[0]), ax[1]))
        if isinstance(m, ir.Move):
            if m.how == "along":
                ax, sign = m.direction[1], (1.0 if m.direction[0] == "+" else -1.0)
                vel = speed if sign > 0 else P.Op(op="neg", args=(speed,))
                target_of((ax, P.AxisProgram(mode="p", velocity=vel, source=src, span=m.span)))
                return
            scale = unit_scale(m.point.unit) if m.point and m.point.unit else 1.0
            for ax, c in zip(AXES, m.point.coords if m.point else ()):
                if c is None:
                    continue
                target_of((ax, P.AxisProgram(mode="p", target=self.low.expr(c, scale), relative=m.how == "by", speed=speed,
                                             source=src, span=m.span)))
            return
        if isinstance(m, ir.Touch):
            n = self.low.inward(m.face)
            from .claims import axis_of

            got = axis_of(n)
            if got is None:
                self.sink.error("M002", f"touch on face {m.face}: its normal is not along a task axis", m.span)
                return
            ax, sign = got
            vel = speed if sign > 0 else P.Op(op="neg", args=(speed,))
            target_of((ax, P.AxisProgram(mode="p", velocity=vel, source=src, span=m.span)))
            if not any(isinstance(g, ir.Until) for g in m.guards):
                until.append(P.PCompare(op=">", left=P.Measure(func="force_on", args=(m.who,), normal=n), right=P.Const(value=DEFAULT_TOUCH)))
            return
        if isinstance(m, ir.Hold):
            for ax in AXES:
                target_of((ax, P.AxisProgram(mode="p", source=src, span=m.span)))

    def step_state(self, name: str, origin: str, role: str, step: ir.Step, base: dict[tuple[str, str], Claim],
                   body_steps: dict[str, str], default_timeout: ir.Timeout | None, description: str | None,
                   moved: set[tuple[str, str]] | None = None) -> P.PState:
        """One step. `moved`: finger axes an earlier step of the same body moved; they hold
        where that step left them (and this step's moves are added to it)."""
        claims: dict[tuple[str, str], P.AxisProgram] = {}
        hand: dict[str, P.AxisProgram] = {}
        until: list[P.PCond] = []
        guards: list[P.PGuard] = []
        timeout = default_timeout
        for m in step.motions:
            self.motion_claims(m, hand, claims, until)
        all_guards = [*step.guards, *(g for m in step.motions for g in m.guards)]
        for g in all_guards:
            if isinstance(g, ir.Until):
                until.append(self.low.cond(g.cond))
            elif isinstance(g, ir.When):
                guards.append(self.guard("watch", g, body_steps))
            elif isinstance(g, ir.Then):
                guards.append(self.guard("exit", g, body_steps))
            elif isinstance(g, ir.Timeout):
                timeout = g
        fingers = self.axes_of(base, settle=True)
        for f, ax in moved or ():
            if f in fingers:
                fingers[f][ax] = P.AxisProgram(mode="p", source="hold (moved by an earlier step)")
        for (f, ax), prog in claims.items():
            if f in fingers:
                fingers[f][ax] = prog
        if moved is not None:
            moved.update(k for k, prog in claims.items() if k[0] in fingers)
        explicit_until = [g for g in all_guards if isinstance(g, ir.Until)]
        if explicit_until or until:
            done = _all(until)
        elif any(p.target is not None or p.velocity is not None for p in [*claims.values(), *hand.values()]):
            done = P.Arrived()
        else:
            done = P.PTrue()
        return P.PState(
            name=name, origin=origin, role=role, description=step.description or description,
            fingers=fingers, hand=hand or None, senses=tuple(self.sense(x) for x in step.senses),
            guards=tuple(guards), done=done,
            timeout=self.seconds(timeout.duration) if timeout else None,
            timeout_target=self.target_name(timeout.target, body_steps) if timeout and timeout.target else self.fail("timeout"),
            span=step.span,
        )

    def guard(self, kind: str, g: ir.When | ir.Then, body_steps: dict[str, str], counter: str | None = None) -> P.PGuard:
        bound = g.bound
        cond = self.low.cond(g.cond) if isinstance(g, ir.When) else P.PTrue()
        return P.PGuard(kind=kind, cond=cond, target=self.target_name(g.target, body_steps),
                        bound=bound, counter=counter or (f"{g.target}@{g.span.line}" if bound and g.span else g.target if bound else None),
                        on_exceed=self.fail("loop_bound_exceeded") if bound else None, span=g.span)

    def sense(self, s: ir.Sense) -> P.PSense:
        return P.PSense(name=s.name, value=self.low.expr(s.value), at=s.at, span=s.span)

    # ------------------------------------------------------------------ entries
    def needs_acquire(self, state: str, via: ir.Transition | None) -> bool:
        sl = self.lowered.get(state)
        if sl is None or not any(g.acquire for g in sl.grasps):
            return False
        grasp = next(g for g in sl.grasps if g.acquire)
        if via is None:
            return True
        src = self.lowered.get(via.source)
        if src is None or not any(str(a) == grasp.action for a in src.actions):
            return True
        moved = {m.who for st in via.steps for m in st.motions}
        return any(f in moved for f, _, _ in grasp.all_fingers)

    def entry(self, state: str, via: ir.Transition | None) -> str:
        sl = self.lowered.get(state)
        if sl is None:
            return self.fail(state)
        if self.needs_acquire(state, via):
            return f"{state}.close"
        return state

    # ------------------------------------------------------------------ assembly
    def build_state(self, sl: StateLowering) -> None:
        s = sl.state
        body_steps = {st.name: f"{s.name}.{st.name}" for st in s.steps if st.name}
        timeout = next((g for g in s.guards if isinstance(g, ir.Timeout)), None)
        seq: list[P.PState] = []
        # acquisition, built only if some entry needs it
        grasp = next((g for g in sl.grasps if g.acquire), None)
        incoming = self.into.get(s.name, [])
        wants_acquire = grasp is not None and (
            any(self.needs_acquire(s.name, t) for t in incoming) or s.name == self.task.initial_state
        )
        if grasp is not None and grasp.acquire and len(grasp.all_fingers) != 2:
            self.sink.warning("W011", f"{grasp.action}: the grasp acquisition closes two fingers; it is skipped", s.span)
            wants_acquire = False
        if wants_acquire and grasp is not None:
            seq.extend(self.acquisition(s, sl, grasp, timeout))
        until = [g for g in s.guards if isinstance(g, ir.Until)]
        main_done = _all([self.low.cond(g.cond) for g in until]) if until else _all(sl.done)
        main = P.PState(
            name=s.name, origin=s.name, role="state", description=s.description,
            fingers=self.axes_of(sl.claims, settle=False), activities=tuple(sl.activities),
            done=main_done, alternative=sl.alternative + 1 if s.isolation and len(s.isolation.alternatives) > 1 else None,
            timeout=self.seconds(timeout.duration) if timeout else None,
            timeout_target=self.target_name(timeout.target, body_steps) if timeout and timeout.target else self.fail("timeout"),
            span=s.span,
        )
        seq.append(main)
        retry = self.insert_retry(s, sl, main, timeout, body_steps)
        moved: set[tuple[str, str]] = set()
        for i, st in enumerate(s.steps, 1):
            name = body_steps.get(st.name or "", f"{s.name}.{i}")
            seq.append(self.step_state(name, s.name, "step", st, sl.claims, body_steps, timeout, None, moved))
        # senses of the whole state: at start on the first, at end on the last
        starts = tuple(self.sense(x) for x in s.senses if x.at == "start")
        ends = tuple(self.sense(x) for x in s.senses if x.at == "end")
        if starts:
            seq[0] = _with(seq[0], senses=starts + seq[0].senses)
        if ends:
            seq[-1] = _with(seq[-1], senses=seq[-1].senses + ends)
        # chain them: each done -> the next
        for k in range(len(seq) - 1):
            if seq[k].role == "acquire":
                continue  # acquisition states wire themselves
            seq[k] = _with(seq[k], guards=seq[k].guards + (P.PGuard(kind="exit", cond=P.PTrue(), target=seq[k + 1].name),))
        seq[-1] = _with(seq[-1], guards=seq[-1].guards + tuple(self.exits(s, body_steps)))
        if retry is not None:
            seq.append(retry)
        sl.names = [x.name for x in seq]
        self.states.extend(seq)

    def acquisition(self, s: ir.State, sl: StateLowering, g: GraspInfo, timeout: ir.Timeout | None) -> list[P.PState]:
        (fa, axa, sa), (fb, axb, sb) = g.all_fingers
        base = self.axes_of(sl.claims, settle=True)
        travel_t = g.travel / max(g.speed.value if isinstance(g.speed, P.Const) else DEFAULT_SPEED, 1e-6)
        # the fixed side never moves: the one the task names, else one the hand holds rigid;
        # Michelman's two-sided closing where neither is
        still = g.fixed if g.written else next((f for f in (fa, fb) if f in self.rigid), None)

        def closing(which: list[tuple[str, str, float]]) -> dict[str, dict[str, P.AxisProgram]]:
            rows = {f: {ax: P.AxisProgram(mode="p", source=g.action + " (acquire)") for ax in AXES} for f in self.fingers}
            for f in self.fingers:
                rows[f] = {ax: (base[f][ax] if base[f][ax].mode == "p" else P.AxisProgram(mode="p", source="hold")) for ax in AXES}
            for f, ax, sign in which:
                vel = g.speed if sign > 0 else P.Op(op="neg", args=(g.speed,))
                rows[f][ax] = P.AxisProgram(mode="p", velocity=vel, source=g.action + " (acquire: close)", span=s.span)
            for f, ax, sign in g.all_fingers:
                if (f, ax, sign) not in which:
                    rows[f][ax] = P.AxisProgram(mode="p", source=g.action + " (acquire: stop at contact)", span=s.span)
            return rows

        def touched(f: str, ax: str, sign: float, thr: P.PExpr) -> P.PCond:
            n = [0.0, 0.0, 0.0]
            n[AXIS_INDEX[ax]] = sign
            return P.PCompare(op=">", left=P.Measure(func="force_on", args=(f,), normal=tuple(n)), right=thr)

        tgt = self.fail(timeout.target) if timeout and timeout.target and timeout.target in self.scope.failures else self.fail("timeout")
        if still is not None:
            f, ax, sign = next(x for x in g.all_fingers if x[0] != still)
            return [P.PState(
                name=f"{s.name}.close", origin=s.name, role="acquire",
                description=f"{g.action}: {still} is the fixed side; close {f} against it until f_thresh2",
                fingers=closing([(f, ax, sign)]),
                guards=(P.PGuard(kind="exit", cond=P.PTrue(), target=s.name),),
                done=touched(f, ax, sign, g.close_force), timeout=travel_t, timeout_target=tgt, span=s.span,
            )]
        close = P.PState(
            name=f"{s.name}.close", origin=s.name, role="acquire",
            description=f"{g.action}: close both fingers until one touches (f_thresh1)",
            fingers=closing([(fa, axa, sa), (fb, axb, sb)]),
            guards=(
                P.PGuard(kind="watch", cond=touched(fa, axa, sa, g.touch_force), target=f"{s.name}.close.{fb}"),
                P.PGuard(kind="watch", cond=touched(fb, axb, sb, g.touch_force), target=f"{s.name}.close.{fa}"),
            ),
            done=P.PNot(item=P.PTrue()), timeout=travel_t, timeout_target=tgt, span=s.span,
        )
        seconds = []
        for f, ax, sign in ((fb, axb, sb), (fa, axa, sa)):
            seconds.append(P.PState(
                name=f"{s.name}.close.{f}", origin=s.name, role="acquire",
                description=f"{g.action}: the other finger stopped; close {f} until f_thresh2",
                fingers=closing([(f, ax, sign)]),
                guards=(P.PGuard(kind="exit", cond=P.PTrue(), target=s.name),),
                done=touched(f, ax, sign, g.close_force), timeout=travel_t, timeout_target=tgt, span=s.span,
            ))
        return [close, *seconds]

    def insert_retry(self, s: ir.State, sl: StateLowering, main: P.PState, timeout, body_steps) -> P.PState | None:
        act = next((a for a in sl.activities if a.kind == "insert"), None)
        if act is None or act.params.get("retries", 0) < 1:
            return None
        failed_target = next(
            (g.target for g in s.guards if isinstance(g, ir.When) and isinstance(g.cond, ir.Truthy)
             and isinstance(g.cond.expr, ir.Attr) and g.cond.expr.name == "failed"),
            "insert_failed",
        )
        axis = AXES[int(act.params["push_axis"])]
        sign = act.params["push_sign"]
        n = [0.0, 0.0, 0.0]
        n[AXIS_INDEX[axis]] = sign
        stuck = P.PAny(items=(
            P.PCompare(op=">", left=P.Measure(func="force_on", args=(act.finger,), normal=tuple(n)), right=_setting(act, "max_force")),
            P.PTruth(expr=P.Result(action=act.action, name="stalled")),
        ))
        name = f"{s.name}.retry"
        guard = P.PGuard(kind="watch", cond=stuck, target=name, bound=int(act.params["retries"]), counter=name,
                         on_exceed=self.target_name(failed_target, body_steps),
                         results=(P.SetResult(action=act.action, name="failed", value=1.0),), span=s.span)
        self.states_patch[main.name] = guard
        fingers = self.axes_of(sl.claims, settle=True)
        fingers[act.finger][axis] = P.AxisProgram(mode="p", target=_scaled(_setting(act, "backoff"), -sign), relative=True,
                                                  speed=P.Const(value=0.01), source=f"{act.action} (back off)", span=s.span)
        return P.PState(name=name, origin=s.name, role="retry", description=f"{act.action}: too much force; back off, then push again",
                        fingers=fingers, guards=(P.PGuard(kind="exit", cond=P.PTrue(), target=s.name),), done=P.Arrived(),
                        timeout=5.0, timeout_target=self.fail("timeout"), span=s.span)

    def exits(self, s: ir.State, body_steps: dict[str, str]) -> list[P.PGuard]:
        out = [self.guard("exit", g, body_steps) for g in s.guards if isinstance(g, ir.When)]
        leaving = self.out_of.get(s.name, [])
        for t in leaving:
            first = self.transition_entry(t)
            out.append(P.PGuard(kind="exit", cond=self.low.cond(t.when) if t.when is not None else P.PTrue(), target=first,
                                bound=t.bound, counter=f"{t.source}->{t.target}" if t.bound else None,
                                on_exceed=self.fail("loop_bound_exceeded") if t.bound else None, span=t.span))
        if not leaving and s.name == self.scope.goal:
            out.append(P.PGuard(kind="exit", cond=P.PTrue(), target="done"))
        return out

    def transition_entry(self, t: ir.Transition) -> str:
        if t.steps:
            first = t.steps[0]
            return f"{t.source}->{t.target}" + (f".{first.name}" if first.name else ("" if len(t.steps) == 1 else ".1"))
        return self.entry(t.target, t)

    def build_transition(self, t: ir.Transition) -> None:
        if not t.steps:
            return
        src, dst = self.lowered.get(t.source), self.lowered.get(t.target)
        shared: dict[tuple[str, str], Claim] = {}
        if src and dst:
            both = {str(a) for a in src.actions} & {str(a) for a in dst.actions}
            shared = {k: c for k, c in src.claims.items() if c.action in both}
        base = f"{t.source}->{t.target}"
        names = [base + (f".{st.name}" if st.name else ("" if len(t.steps) == 1 else f".{i}")) for i, st in enumerate(t.steps, 1)]
        body_steps = {st.name: n for st, n in zip(t.steps, names) if st.name}
        timeout = next((g for g in t.guards if isinstance(g, ir.Timeout)), None)
        moved: set[tuple[str, str]] = set()
        seq = [self.step_state(n, base, "transition", st, shared, body_steps, timeout, t.description, moved) for n, st in zip(names, t.steps)]
        if t.senses:
            seq[-1] = _with(seq[-1], senses=seq[-1].senses + tuple(self.sense(x) for x in t.senses))
        for k in range(len(seq)):
            target = seq[k + 1].name if k + 1 < len(seq) else self.entry(t.target, t)
            seq[k] = _with(seq[k], guards=seq[k].guards + (P.PGuard(kind="exit", cond=P.PTrue(), target=target),))
        self.states.extend(seq)

    def build(self) -> P.Program | None:
        self.states_patch: dict[str, P.PGuard] = {}
        self.lower_states()
        for s in self.task.states:
            self.build_state(self.lowered[s.name])
        for t in self.task.transitions:
            self.build_transition(t)
        if self.states_patch:
            self.states = [_with(x, guards=x.guards + (self.states_patch[x.name],)) if x.name in self.states_patch else x for x in self.states]
        for f in IMPLICIT_FAILURES:
            if f in ("no_way_out", "backend_fault"):
                self.fail(f)
        initial = self.entry(self.task.initial_state, None) if self.task.initial_state else None
        if initial is None:
            return None
        return P.Program(
            task=self.task.name, fingers=tuple(self.fingers), plane=self.task.plane, scene=self.task.scene,
            params={k: v for k, v in self.folder.values.items()}, initial=initial, states=tuple(self.states),
            failures=tuple(self.failures.values()), source=self.task.span.file if self.task.span else None,
        )


def _with(state: P.PState, **changes) -> P.PState:
    from dataclasses import replace

    return replace(state, **changes)


def _all(conds: list[P.PCond]) -> P.PCond:
    if not conds:
        return P.PTrue()
    if len(conds) == 1:
        return conds[0]
    return P.PAll(items=tuple(conds))


def _motion_text(m) -> str:
    from ..formatter import motion

    try:
        return motion(m)
    except Exception:  # pragma: no cover - formatting a motion never fails for checked IR
        return m.kind


def lower_task(scope: Scope, *, caps=None, hand_name: str | None = None,
               rigid: frozenset[str] = frozenset()) -> tuple[P.Program | None, list[Diagnostic]]:
    """Lower a checked task (its scope) to a program, and check the program (K0xx).

    `caps` maps task fingers to `checks.FingerCaps` of a hand (force sensing, force
    limit) for the hand-specific checks; `rigid` names the task fingers a hand holds rigid
    on its palm: a grasp's acquisition closes only the other side against them (as against
    a fixed finger the task names). Returns (None, diagnostics) on errors.
    """
    enabled = gc.isenabled()
    gc.disable()  # as in loader.load_text: many objects, few freed, nothing cyclic to find
    try:
        return _lower(scope, caps, hand_name, frozenset(rigid))
    finally:
        if enabled:
            gc.enable()


def _lower(scope: Scope, caps, hand_name: str | None,
           rigid: frozenset[str] = frozenset()) -> tuple[P.Program | None, list[Diagnostic]]:
    from .checks import check_program

    sink = Sink()
    builder = _Assembler(scope, sink, rigid)
    program = builder.build()
    diags = sorted(sink.items, key=sort_key)
    if program is None or any(d.is_error for d in diags):
        return None, diags
    mu = builder.folder.values.get("mu")
    grasps = {name: sl.grasps for name, sl in builder.lowered.items()}
    diags += check_program(program, grasps, mu=mu if isinstance(mu, float) else None, caps=caps, hand_name=hand_name)
    diags.sort(key=sort_key)
    if any(d.is_error for d in diags):
        return None, diags
    return program, diags


def _setting(act: P.Activity, name: str) -> P.PExpr:
    """An activity's setting as a program expression: its number, or the expression of the
    hand that the interpreter evaluates when the state is entered (`P.Activity.settings`)."""
    e = act.settings.get(name)
    return e if e is not None else P.Const(value=act.params[name])
