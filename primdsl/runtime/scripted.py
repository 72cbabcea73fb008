"""A scripted backend: fingertips that go where they are told, forces from a story.

For tests, dry runs, and as the model for a real driver: `ScriptedBackend` implements
the `primdsl.backend.Backend` protocol with no physics. Every commanded position is
reached at once; a finger in force mode stays where it is. What the fingertips *feel*
comes from a `Story`: readings per program state and search profiles (the
concavo-convex force of a stroke, with gaps at given places). `default_story(program)`
takes every state's first way forward; stories in TOML files override it (`load_story`,
in `primdsl.runtime.story_file`; docs/stories.md).
"""
from __future__ import annotations

import math
from dataclasses import field
from functools import cached_property
from typing import Sequence

from primdsl.records import record
from ..backend import AXES, HAND, AxisCommand, FingerInfo, resend_command
from ..lower import program as P
from primdsl.names import AXIS_INDEX


@record(kw_only=False)
class Reading:
    """While in `state` (visits `visits`, () = all) from `after` s on, `finger` feels `force` (N).

    Readings of one finger in one state add up."""

    state: str
    finger: str
    force: tuple[float, float, float]
    after: float = 0.0
    visits: tuple[int, ...] = ()


@record(kw_only=False)
class SearchProfile:
    """The normal force a finger feels along a stroke: `high` N, with Gaussian dips of
    `depth` N and width `width` m at `gaps` (task-frame stroke coordinates, m), and no
    force past `top` (the face ends there)."""

    state: str
    finger: str
    axis: str  # the pushing axis
    stroke_axis: str
    sign: float  # sign of the force into the face along `axis`
    gaps: tuple[float, ...]
    top: float | None = None
    high: float = 0.7
    depth: float = 0.6
    width: float = 0.0015

    def force(self, s: float) -> float:
        if self.top is not None and (s - self.top) * self._direction > 0:
            return 0.0
        two_w2 = 2 * self.width**2
        reach = 40.0 * self.width  # farther off a gap its dip, exp(-800), is exactly 0.0: skipped
        dips = 0
        for g in self.gaps:
            d = s - g
            if -reach < d < reach:
                dips += self.depth * math.exp(-(d**2) / two_w2)
        return self.high - dips

    def _up(self) -> bool:
        return not self.gaps or self.top is None or self.top >= self.gaps[-1]

    @cached_property
    def _direction(self) -> int:  # 1 up the stroke, -1 down it (looked at every period)
        return 1 if self._up() else -1


@record(frozen=False, kw_only=False)
class Story:
    name: str = "default"
    description: str = ""
    readings: list[Reading] = field(default_factory=list)
    searches: list[SearchProfile] = field(default_factory=list)

    def merged(self, other: "Story") -> "Story":
        """`other` over this story: its readings replace this story's for the (state,
        finger) pairs they name, its search profiles those of the states they name."""
        keys = {(r.state, r.finger) for r in other.readings}
        states = {s.state for s in other.searches}
        return Story(
            name=other.name, description=other.description,
            readings=[r for r in self.readings if (r.state, r.finger) not in keys] + other.readings,
            searches=[s for s in self.searches if s.state not in states] + other.searches,
        )


# ------------------------------------------------------------------ the default story


def _force_for(cond: P.PCond, margin: float = 1.5) -> list[tuple[str, tuple[float, float, float]]]:
    """Forces that make a condition true (where the condition is about forces)."""
    out: list[tuple[str, tuple[float, float, float]]] = []
    k = cond.kind
    if k in ("all", "any"):
        items = cond.items if k == "all" else cond.items[:1]
        for x in items:
            out += _force_for(x, margin)
        return out
    if k == "truth" and cond.expr.kind == "measure" and cond.expr.func == "contact":
        over = _const(cond.expr.threshold) if cond.expr.threshold is not None else 0.1
        return [(cond.expr.args[0], (0.0, 0.0, max(0.5, over * margin, over + 0.2)))]
    if k == "compare":
        left, right = cond.left, cond.right
        if left.kind == "measure" and right.kind == "const" and cond.op in (">", ">="):
            m, v = left, right.value
            want = max(v * margin, v + 0.2)
            if m.func == "force_on" and m.normal:
                return [(m.args[0], tuple(n * want for n in m.normal))]  # type: ignore[misc]
            if m.func == "force" and m.component in AXIS_INDEX:
                f = [0.0, 0.0, 0.0]
                f[AXIS_INDEX[m.component]] = want
                return [(m.args[0], tuple(f))]  # type: ignore[list-item]
        if left.kind == "measure" and right.kind == "op" and cond.op in (">", ">="):
            m = left
            if m.func == "force_on" and m.normal:
                want = 10.0
                return [(m.args[0], tuple(n * want for n in m.normal))]  # type: ignore[misc]
    return out


def _finishes_alone(c: P.PCond) -> bool:
    """Does the condition come true without any reading (trajectories, time)?"""
    k = c.kind
    if k in ("true", "arrived"):
        return True
    if k == "all":
        return all(_finishes_alone(x) for x in c.items)
    if k == "any":
        return any(_finishes_alone(x) for x in c.items)
    if k == "compare" and c.left.kind == "measure" and c.left.func == "elapsed":
        return True
    return False


def _arrives(state: P.PState, c: P.PCond) -> bool:
    """An 'arrived' that only velocity moves feed never comes true."""
    if c.kind == "arrived":
        rows = [state.fingers.get(f, {}) for f in (c.fingers or state.fingers)]
        progs = [p for row in rows for p in row.values()] + list((state.hand or {}).values())
        return not any(p.velocity is not None for p in progs)
    if c.kind == "all":
        return all(_arrives(state, x) for x in c.items)
    return True


def default_story(program: P.Program) -> Story:
    failures = {f.name for f in program.failures}
    story = Story(name="default", description="every state takes its first way forward")
    for st in program.states:
        readings: list[tuple[str, tuple[float, float, float]]] = []
        alone = _finishes_alone(st.done) and _arrives(st, st.done)
        if not alone:
            watch = next((g for g in st.guards if g.kind == "watch" and g.target not in failures and _force_for(g.cond)), None)
            if watch is not None and not _force_for(st.done):
                readings += _force_for(watch.cond)
            else:
                readings += _force_for(st.done)
        for g in st.guards:
            if g.kind == "exit" and g.target not in failures:
                readings += _force_for(g.cond)
                break
        for finger, force in readings:
            story.readings.append(Reading(state=st.name, finger=finger, force=force, after=0.05))
        for act in st.activities:
            if act.kind != "search":
                continue
            prog = st.fingers[act.finger][act.stroke_axis or "z"]
            stroke = prog.target.value if isinstance(prog.target, P.Const) else 0.04
            story.searches.append(SearchProfile(
                state=st.name, finger=act.finger, axis=act.axis, stroke_axis=act.stroke_axis or "z",
                sign=1.0 if (st.fingers[act.finger][act.axis].force is None or _const(st.fingers[act.finger][act.axis].force) >= 0) else -1.0,
                gaps=(0.3 * stroke, 0.6 * stroke), top=0.85 * stroke,
            ))
    return story


def _const(e: P.PExpr | None) -> float:
    return e.value if isinstance(e, P.Const) else 1.0


# ------------------------------------------------------------------ the backend


class ScriptedBackend:
    """Backend protocol with perfect position tracking and forces from a story.

    Search profiles are relative to where the stroke starts: the first position the
    finger has on entering the state is the stroke's origin (so gaps at 12 mm mean
    12 mm up the stroke).

    With ``ramps=True`` it `follows_ramps` (moves ramps and dithers on its own, see
    `AxisCommand`); otherwise it holds what it is sent.
    """

    def __init__(self, fingers: Sequence[str | FingerInfo], story: Story | None = None, *, control_period: float = 0.001,
                 start: dict[str, tuple[float, float, float]] | None = None, hand: bool = True,
                 ramps: bool = False) -> None:
        self.control_period = control_period
        self.follows_ramps = ramps
        self._ramps: dict[tuple[str, int], list] = {}  # (finger, axis index) -> [command, periods since it]
        infos = [f if isinstance(f, FingerInfo) else FingerInfo(f) for f in fingers]
        self._info = [i for i in infos if i.name != HAND]
        self._hand = hand
        self.story = story or Story()
        self.t = 0.0
        start = start or {}
        self.pos = {i.name: list(start.get(i.name, (0.0, 0.0, 0.0))) for i in self._info}
        self.pos[HAND] = list(start.get(HAND, (0.0, 0.0, 0.0)))
        self.state = ""
        self.state_t0 = 0.0
        self.visits: dict[str, int] = {}
        self.entered: list[str] = []
        self.commands: dict[tuple[str, str], AxisCommand] = {}
        self._stroke0: dict[str, float] = {}
        self._here: dict[str, tuple[list, list, list]] = {}  # finger -> (readings, searches, settled) of this state's visit

    def fingers(self) -> list[FingerInfo]:
        return [*self._info] + ([FingerInfo(HAND, AXES, False)] if self._hand else [])

    def start(self) -> None:
        self.t = 0.0

    def command(self, finger: str, axis: str, cmd: AxisCommand) -> None:
        self.commands[(finger, axis)] = cmd
        key = (finger, AXIS_INDEX[axis])
        self._ramps.pop(key, None)
        if cmd.mode in ("p", "i"):
            if self.follows_ramps and (cmd.velocity or cmd.dither):
                self._ramps[key] = [cmd, 0]
            self.pos[finger][key[1]] = cmd.setpoint(0, self.control_period)

    def resend(self, finger: str, axis: str, position: float) -> None:
        """`primdsl.backend.resend_command`: the axis' last command from `position`."""
        resend_command(self, self.commands[(finger, axis)], finger, axis, position)

    def step(self) -> None:
        self.t += self.control_period
        for (finger, i), r in self._ramps.items():  # perfect tracking of what moves on its own
            cmd, n = r  # n: the period just run
            r[1] = n + 1
            self.pos[finger][i] = cmd.setpoint(n, self.control_period)

    def time(self) -> float:
        return self.t

    def position(self, finger: str) -> tuple[float, float, float]:
        p = self.pos[finger]
        return (p[0], p[1], p[2])

    def force(self, finger: str) -> tuple[float, float, float]:
        here = self._here.get(finger)
        if here is None:  # nothing in the story for this finger in this state
            return (0.0, 0.0, 0.0)
        readings, searches, settled = here
        elapsed = self.t - self.state_t0
        if elapsed >= settled[0]:  # every reading has begun: their sum from now on
            if settled[1] is None:
                fx = fy = fz = 0.0
                for after, (x, y, z) in readings:
                    fx, fy, fz = fx + x, fy + y, fz + z
                settled[1] = (fx, fy, fz)
            fx, fy, fz = settled[1]
        else:
            fx = fy = fz = 0.0
            for after, (x, y, z) in readings:
                if elapsed >= after:
                    fx, fy, fz = fx + x, fy + y, fz + z
        if searches:
            f = [fx, fy, fz]
            p = self.pos[finger]
            for i, n, s in searches:  # stroke axis, pushing axis, profile
                s0 = self._stroke0.setdefault(self.state, p[i])
                f[n] = s.sign * s.force(p[i] - s0)
            return (f[0], f[1], f[2])
        return (fx, fy, fz)

    def enter_state(self, name: str) -> None:
        self.state = name
        self.state_t0 = self.t
        visit = self.visits[name] = self.visits.get(name, 0) + 1
        self.entered.append(name)
        self._stroke0.pop(name, None)
        # what the story says for this visit, by finger: looked up once here, not each period
        here: dict[str, tuple[list, list, list]] = {}
        for r in self.story.readings:
            if r.state == name and (not r.visits or visit in r.visits):
                here.setdefault(r.finger, ([], [], [0.0, None]))[0].append((r.after - 1e-12, r.force))
        for sp in self.story.searches:
            if sp.state == name:
                here.setdefault(sp.finger, ([], [], [0.0, None]))[1].append((AXIS_INDEX[sp.stroke_axis], AXIS_INDEX[sp.axis], sp))
        for readings, _, settled in here.values():  # [when the last reading begins, their sum then]
            settled[0] = max((after for after, _ in readings), default=0.0)
        self._here = here

    def stop(self) -> None:
        pass

