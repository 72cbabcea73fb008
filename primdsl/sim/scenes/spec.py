"""Scene files: a scene as data (TOML, with MJCF where geometry needs it), read and checked.

`load_scene_file(path)` returns a `SceneSpec` and the diagnostics of the file: every
problem of the file at once, each ``file:line:col: error[Cnnn]: message`` with the line
and a caret (tomllib gives no positions, so a small scan of the text finds the line and
column of every key and value; an error inside a predicate points into the string). A
file with errors gives ``spec=None``. Nothing here imports mujoco or numpy: ``primdsl
scene check`` and the fit check of ``primdsl run`` (`fit_problems`) run without them.
docs/scenes.md is the reference of every key, its unit and its default.

Values with a dimension are strings with their unit, as in a task file: ``"40 mm"``,
``"50 g"``, ``"30 deg"``; a vector is one string ``"0, 0, -20 mm"`` (the last unit applies
to items without one) or an array of such strings; a range ``"40..80 g"`` (or ``"-2 mm..2
mm"``) is drawn uniformly per trial from the trial's seed. Plain numbers (friction) may
be ranges too: ``"0.6..1.0"``.

Predicates (``success``, ``[[failure]] when``; `primdsl.sim.scenes.predicates`) are a
small language over the physics:
measures ``rise(B)``, ``moved(B)``, ``rotation(B)`` (any turn since the start), ``tilt(B)``
(how far the body's z axis turned away from where it pointed at the start),
``position(B).x|y|z``, ``joint(J)``
compared with a quantity (``rise(box) > 20 mm``); ``contact(A, B)``; each optionally
``for D`` (true for the last D of the trial), ``ever(P)``, combined with ``not``, ``and``,
``or`` and parentheses. B is a body, a body of an included MJCF or a finger name.
"""
from __future__ import annotations

import math
import re
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

from primdsl.records import record
from primdsl import units as U
from primdsl.diagnostics import Diagnostic, did_you_mean, error
from primdsl.hands.load import key_places
from primdsl.source import Source, Span
from primdsl.sim.scenes.predicates import parse_predicate

KeyPath = tuple[Any, ...]
SHAPES = ("box", "cylinder", "capsule", "sphere", "mesh")
SIDES = {"+x": (1.0, 0.0, 0.0), "-x": (-1.0, 0.0, 0.0), "+y": (0.0, 1.0, 0.0),
         "-y": (0.0, -1.0, 0.0), "+z": (0.0, 0.0, 1.0), "-z": (0.0, 0.0, -1.0)}
JOINT_TYPES = ("hinge", "slide")
COLORS = {"red": (0.8, 0.2, 0.2, 1), "green": (0.2, 0.65, 0.3, 1), "blue": (0.2, 0.4, 0.8, 1),
          "yellow": (0.9, 0.8, 0.2, 1), "orange": (0.9, 0.55, 0.2, 1), "white": (0.95, 0.95, 0.95, 1),
          "grey": (0.6, 0.6, 0.6, 1), "gray": (0.6, 0.6, 0.6, 1), "black": (0.1, 0.1, 0.1, 1),
          "wood": (0.62, 0.48, 0.33, 1), "steel": (0.7, 0.72, 0.75, 1), "paper": (0.96, 0.95, 0.9, 1)}


# ---------------------------------------------------------------------- values
@record(kw_only=False)
class Q:
    """A value in SI, fixed (lo == hi) or a range drawn per trial."""

    lo: float
    hi: float

    @property
    def fixed(self) -> bool:
        return self.lo == self.hi

    def draw(self, rng: Any) -> float:
        return self.lo if self.fixed else float(rng.uniform(self.lo, self.hi))

    @staticmethod
    def of(v: float) -> "Q":
        return Q(float(v), float(v))


V3 = tuple[Q, Q, Q]
ZERO3: V3 = (Q.of(0), Q.of(0), Q.of(0))


@record(kw_only=False)
class BodySpec:
    name: str
    shape: str
    size: tuple[Q, ...]  # full extents: box (x, y, z); cylinder/capsule (radius, length); sphere (radius,)
    pos: V3  # world, m
    euler: V3  # rad, xyz
    free: bool = False
    mass: Q | None = None
    friction: Q = Q.of(1.0)
    color: tuple[float, float, float, float] = (0.6, 0.6, 0.6, 1.0)
    parent: str | None = None
    mesh: str | None = None  # an absolute path
    scale: float = 1.0
    span: Span | None = None


@record(kw_only=False)
class JointSpec:
    name: str
    body: str
    type: str  # hinge | slide
    axis: tuple[float, float, float]
    pos: V3 | None  # world anchor; None: the body's centre
    range: tuple[Q, Q] | None
    stiffness: Q = Q.of(0.0)
    damping: Q = Q.of(0.0)
    friction: Q = Q.of(0.0)
    spring_ref: Q = Q.of(0.0)
    span: Span | None = None


@record(kw_only=False)
class MjcfSpec:
    file: str | None  # absolute path
    xml: str | None
    pos: V3
    prefix: str
    bodies: tuple[str, ...] = ()  # prefixed names found in it
    joints: tuple[str, ...] = ()
    span: Span | None = None


@record(kw_only=False)
class FaceSpec:
    id: str
    body: str
    side: str
    description: str = ""
    span: Span | None = None

    @property
    def normal(self) -> tuple[float, float, float]:
        return SIDES[self.side]


@record(kw_only=False)
class FingerSpec:
    name: str
    start: V3  # fingertip centre at the start, task frame, m
    radius: Q = Q.of(0.006)
    friction: Q = Q.of(1.0)
    travel: float = 0.15
    span: Span | None = None


@record(kw_only=False)
class CameraSpec:
    name: str
    pos: tuple[float, float, float]  # world
    look_at: tuple[float, float, float]
    fovy: float = 45.0  # deg (MuJoCo's unit for fovy)


@record(kw_only=False)
class LightSpec:
    pos: tuple[float, float, float]
    dir: tuple[float, float, float]
    diffuse: float = 0.7


@record(kw_only=False)
class Predicate:
    text: str
    tree: Any
    span: Span | None = None


@record(kw_only=False)
class FailureSpec:
    cls: str
    when: Predicate


@record(frozen=False, kw_only=False)
class SceneSpec:
    """A checked scene file (see docs/scenes.md); lengths m, masses kg, angles rad."""

    name: str
    path: str
    description: str = ""
    aliases: tuple[str, ...] = ()
    timestep: float = 0.001
    settle: float = 0.2
    sensor_noise: float = 0.01
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)  # world position of the task frame
    palm: V3 = (Q.of(0), Q.of(0), Q.of(0.1))  # task frame
    bodies: tuple[BodySpec, ...] = ()
    joints: tuple[JointSpec, ...] = ()
    mjcf: tuple[MjcfSpec, ...] = ()
    faces: tuple[FaceSpec, ...] = ()
    fingers: tuple[FingerSpec, ...] = ()
    cameras: tuple[CameraSpec, ...] = ()
    lights: tuple[LightSpec, ...] = ()
    success: Predicate | None = None
    failures: tuple[FailureSpec, ...] = ()
    otherwise: str = "failed"
    fault_bodies: tuple[str, ...] = ()  # bodies a fault profile's pose error shifts
    source: Source | None = None

    def body_names(self) -> list[str]:
        return [b.name for b in self.bodies] + [n for m in self.mjcf for n in m.bodies]

    def joint_names(self) -> list[str]:
        return [j.name for j in self.joints] + [n for m in self.mjcf for n in m.joints]


# ---------------------------------------------------------------------- the loader
class _Ctx:
    """Collects diagnostics with positions from the key paths of one file."""

    def __init__(self, path: str, text: str) -> None:
        self.path, self.text = path, text
        self.source = Source(path, text)
        self.where = key_places(text)
        self.diags: list[Diagnostic] = []

    def span(self, path: KeyPath, *, value: bool = True, offset: int | None = None, length: int = 0) -> Span:
        for end in range(len(path), 0, -1):
            w = self.where.get(path[:end])
            if w is not None:
                if end < len(path) or not value:
                    c = w.col
                    return Span(self.path, w.line, c, w.line, c + max(1, len(str(path[end - 1]))))
                if offset is not None:
                    c = w.vcol + 1 + offset  # inside a basic string: past its quote
                    return Span(self.path, w.line, c, w.line, c + max(1, length))
                return Span(self.path, w.line, w.vcol, w.line, max(w.vend, w.vcol + 1))
        return Span(self.path, 1, 1, 1, 2)

    def _err(self, code: str, message: str, path: KeyPath, **kw: Any) -> None:
        self.diags.append(error(code, message, self.span(path, **kw)))


_KEYS: dict[str, tuple[str, ...]] = {
    "": ("name", "aliases", "description", "timestep", "settle", "sensor_noise", "frame", "palm", "body", "joint",
         "mjcf", "face", "finger", "camera", "light", "verdict", "failure", "faults"),
    "verdict": ("success", "otherwise"),
    "frame": ("origin",),
    "palm": ("start",),
    "faults": ("bodies",),
    "body": ("name", "shape", "size", "pos", "euler", "free", "mass", "friction", "color", "parent", "mesh", "scale"),
    "joint": ("name", "body", "type", "axis", "pos", "range", "stiffness", "damping", "friction", "spring_ref"),
    "mjcf": ("file", "xml", "pos", "prefix"),
    "face": ("id", "body", "side", "description"),
    "finger": ("name", "start", "radius", "friction", "travel"),
    "camera": ("name", "pos", "look_at", "fovy"),
    "light": ("pos", "dir", "diffuse"),
    "failure": ("class", "when"),
}
_REQUIRED: dict[str, tuple[str, ...]] = {
    "": ("name", "verdict"), "verdict": ("success",), "body": ("name", "shape", "pos"), "joint": ("name", "body", "type", "axis"),
    "face": ("id", "body", "side"), "finger": ("name", "start"), "camera": ("name", "pos", "look_at"),
    "failure": ("class", "when"), "light": ("pos",),
}
_TABLES = ("frame", "palm", "faults", "verdict")
_ARRAYS = ("body", "joint", "mjcf", "face", "finger", "camera", "light", "failure")
_NUM = r"[-+]?(?:\d+(?:\.\d+)?|\.\d+)(?:[eE][-+]?\d+)?"
_PART = re.compile(rf"^\s*({_NUM})\s*([A-Za-z(][A-Za-z0-9*/^() ]*?)?\s*$")
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def load_scene_file(path: str | Path) -> tuple[SceneSpec | None, list[Diagnostic]]:
    """Read and check one scene file; (spec, []) or (None, every error)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        return None, [error("F002", f"not UTF-8 text ({exc.reason})", Span(str(path), 1, 1, 1, 2))]
    except OSError as exc:
        return None, [error("F001", f"cannot read the scene file: {exc.strerror or exc}", None)]
    return scene_from_text(text, str(path))


def scene_from_text(text: str, path: str = "<scene>") -> tuple[SceneSpec | None, list[Diagnostic]]:
    """Parse and check the TOML `text` of a scene file named `path` (relative files it
    names are found beside `path`)."""
    ctx = _Ctx(path, text)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.search(r"\s*\(at line (\d+), column (\d+)\)$", msg)
        line, col = (int(m[1]), int(m[2])) if m else (max(text.count("\n"), 1), 1)
        msg = msg[: m.start()] if m else msg.replace(" (at end of document)", "")
        return None, [error("C001", f"TOML syntax error: {msg}", Span(path, line, col, line, col + 1))]
    spec = _Reader(ctx, Path(path).resolve().parent).read(data)
    if ctx.diags:
        return None, sorted(ctx.diags, key=lambda d: (d.span.line, d.span.col) if d.span else (0, 0))
    spec.source = ctx.source
    return spec, []


class _Reader:
    def __init__(self, ctx: _Ctx, base: Path) -> None:
        self.c, self.base = ctx, base

    # --- value readers: each reports and returns None on a bad value
    def _keys(self, table: dict, kind: str, path: KeyPath) -> None:
        allowed = _KEYS[kind]
        for k in table:
            if k not in allowed:
                hint = did_you_mean(k, allowed) or f"; keys here: {', '.join(allowed)}"
                if kind and k in _KEYS[""]:
                    hint += " (a key of the whole file goes before the first [table])"
                self.c._err("C002", f"unknown key '{k}'{hint}", path + (k,), value=False)
        for k in _REQUIRED.get(kind, ()):
            if k not in table:
                where = f"[[{kind}]]" if kind in _ARRAYS else ("the scene file" if not kind else f"[{kind}]")
                self.c._err("C003", f"{where} needs '{k}'", path if path else ("name",), value=False)

    def _str(self, v: Any, path: KeyPath, what: str = "a string") -> str | None:
        if not isinstance(v, str):
            self.c._err("C004", f"'{path[-1]}' must be {what}, not {_tname(v)}", path)
            return None
        return v

    def _name(self, v: Any, path: KeyPath) -> str | None:
        s = self._str(v, path)
        if s is not None and not _NAME.match(s):
            self.c._err("C009", f"'{s}' is not a name (letters, digits and _, starting with a letter)", path)
            return None
        return s

    def _bool(self, v: Any, path: KeyPath) -> bool | None:
        if not isinstance(v, bool):
            self.c._err("C004", f"'{path[-1]}' must be true or false, not {_tname(v)}", path)
            return None
        return v

    def _q(self, v: Any, path: KeyPath, dim: U.Dim, *, text: str | None = None, offset: int = 0,
           positive: bool = False) -> Q | None:
        """A scalar quantity: '40 mm', '40..80 g', a plain number where dim is NONE."""
        if isinstance(v, bool) or not isinstance(v, (int, float, str)):
            self.c._err("C004", f"'{path[-1]}' must be {U.describe(dim)} written with its unit, not {_tname(v)}", path)
            return None
        if not isinstance(v, str):
            if dim != U.NONE:
                self.c._err("C005", f"'{path[-1]}' needs a unit: {U.describe(dim)} such as \"{v} {_unit(dim)}\"", path)
                return None
            return self._check_pos(Q.of(v), path, positive)
        s = text if text is not None else v
        parts = s.split("..")
        if len(parts) > 2:
            self.c._err("C009", f"cannot read '{s.strip()}': a value or a range 'LOW..HIGH unit'", path, offset=offset, length=len(s))
            return None
        vals: list[tuple[float, str | None]] = []
        for part in parts:
            m = _PART.match(part)
            if not m:
                self.c._err("C009", f"cannot read '{part.strip()}' as {U.describe(dim)}", path, offset=offset, length=len(s))
                return None
            vals.append((float(m[1]), m[2].strip() if m[2] else None))
        unit_text = vals[-1][1] or vals[0][1]
        out = []
        for num, u in vals:
            u = u or unit_text
            if u is None:
                if dim != U.NONE:
                    self.c._err("C005", f"'{s.strip()}' has no unit: {U.describe(dim)} such as '{num:g} {_unit(dim)}'",
                               path, offset=offset, length=len(s))
                    return None
                out.append(num)
                continue
            try:
                unit = U.parse_unit(u)
            except U.UnitError as exc:
                self.c._err("C005", f"{exc}", path, offset=offset, length=len(s))
                return None
            if unit.dim != dim:
                self.c._err("C005", f"'{s.strip()}' is {U.describe(unit.dim)}; '{path[-1]}' is {U.describe(dim)} "
                           f"(e.g. '{_unit(dim)}')", path, offset=offset, length=len(s))
                return None
            out.append(num * unit.scale)
        q = Q(out[0], out[-1])
        if q.lo > q.hi:
            self.c._err("C009", f"the range '{s.strip()}' runs downwards", path, offset=offset, length=len(s))
            return None
        return self._check_pos(q, path, positive)

    def _check_pos(self, q: Q, path: KeyPath, positive: bool) -> Q | None:
        if positive and q.lo <= 0:
            self.c._err("C009", f"'{path[-1]}' must be above zero", path)
            return None
        return q

    def _vec(self, v: Any, path: KeyPath, dim: U.Dim, n: int | tuple[int, ...] = 3, *,
             positive: bool = False) -> tuple[Q, ...] | None:
        """'0, 0, -20 mm' or an array of quantities; `n` items (or one of the counts)."""
        counts = (n,) if isinstance(n, int) else n
        if isinstance(v, str):
            items = v.split(",")
            last = _PART.match(items[-1].split("..")[-1])
            unit = last[2].strip() if last and last[2] else None
            out, off = [], 0
            for it in items:
                txt = it
                if unit and not any((_PART.match(p) or [None, None, None])[2] for p in it.split("..")):
                    txt = f"{it} {unit}"
                q = self._q(txt, path, dim, text=txt, offset=off, positive=positive)
                off += len(it) + 1
                if q is None:
                    return None
                out.append(q)
        elif isinstance(v, list):
            out = []
            for it in v:
                q = self._q(it, path, dim, positive=positive)
                if q is None:
                    return None
                out.append(q)
        else:
            self.c._err("C004", f"'{path[-1]}' must be {counts[0]} values such as \"0, 0, 20 mm\", not {_tname(v)}", path)
            return None
        if len(out) not in counts:
            self.c._err("C009", f"'{path[-1]}' has {len(out)} values; it takes {' or '.join(map(str, counts))}", path)
            return None
        return tuple(out)

    def _fixed3(self, v: Any, path: KeyPath, dim: U.Dim) -> tuple[float, float, float] | None:
        q = self._vec(v, path, dim)
        if q is None:
            return None
        if not all(x.fixed for x in q):
            self.c._err("C009", f"'{path[-1]}' cannot be a range", path)
            return None
        return (q[0].lo, q[1].lo, q[2].lo)

    def _axis(self, v: Any, path: KeyPath) -> tuple[float, float, float] | None:
        if isinstance(v, str) and v.strip() in SIDES:
            return SIDES[v.strip()]
        if isinstance(v, list) and len(v) == 3 and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            n = math.sqrt(sum(float(x) ** 2 for x in v))
            if n > 0:
                return tuple(float(x) / n for x in v)  # type: ignore[return-value]
        self.c._err("C009", f"'{path[-1]}' must be +x, -x, +y, -y, +z, -z or three numbers, not zero", path)
        return None

    def _color(self, v: Any, path: KeyPath) -> tuple[float, float, float, float] | None:
        if isinstance(v, str):
            s = v.strip().lower()
            if s in COLORS:
                return COLORS[s]
            if re.fullmatch(r"#[0-9a-f]{6}([0-9a-f]{2})?", s):
                vals = [int(s[i:i + 2], 16) / 255 for i in range(1, len(s), 2)]
                return tuple(vals + [1.0] * (4 - len(vals)))  # type: ignore[return-value]
        elif isinstance(v, list) and len(v) in (3, 4) and all(isinstance(x, (int, float)) and 0 <= x <= 1 for x in v):
            return tuple([float(x) for x in v] + [1.0] * (4 - len(v)))  # type: ignore[return-value]
        self.c._err("C009", f"'{path[-1]}' must be a colour name ({', '.join(COLORS)}), '#rrggbb' or 3-4 numbers "
                   "from 0 to 1", path)
        return None

    def _file(self, v: Any, path: KeyPath) -> str | None:
        s = self._str(v, path)
        if s is None:
            return None
        f = (self.base / s).resolve()
        if not f.is_file():
            self.c._err("C007", f"file '{s}' not found (relative to the scene file: {f.parent})", path)
            return None
        return str(f)

    def _array(self, data: dict, key: str) -> list[tuple[int, dict]]:
        v = data.get(key, [])
        if not isinstance(v, list) or not all(isinstance(t, dict) for t in v):
            self.c._err("C004", f"'{key}' must be [[{key}]] tables", (key,), value=False)
            return []
        return list(enumerate(v))

    # --- the file
    def read(self, data: dict) -> SceneSpec:
        c = self.c
        self._keys(data, "", ())
        for t in _TABLES:
            if t in data and not isinstance(data[t], dict):
                c.err("C004", f"'{t}' must be a [{t}] table", (t,), value=False)
                data = {**data, t: {}}
        name = self._name(data.get("name", "scene"), ("name",)) or "scene"
        spec = SceneSpec(name=name, path=c.path, description=str(data.get("description", "")))
        if "aliases" in data:
            al = data["aliases"]
            if not isinstance(al, list) or not all(isinstance(x, str) and _NAME.match(x) for x in al):
                c._err("C004", "'aliases' must be a list of names", ("aliases",))
            else:
                spec.aliases = tuple(x.lower() for x in al)
        if "timestep" in data:
            q = self._q(data["timestep"], ("timestep",), U.TIME, positive=True)
            spec.timestep = q.lo if q else spec.timestep
        if "settle" in data:
            q = self._q(data["settle"], ("settle",), U.TIME)
            spec.settle = q.lo if q else spec.settle
        if "sensor_noise" in data:
            q = self._q(data["sensor_noise"], ("sensor_noise",), U.FORCE)
            spec.sensor_noise = q.lo if q else spec.sensor_noise
        fr = data.get("frame", {})
        self._keys(fr, "frame", ("frame",))
        if "origin" in fr:
            o = self._fixed3(fr["origin"], ("frame", "origin"), U.LENGTH)
            spec.origin = o or spec.origin
        pa = data.get("palm", {})
        self._keys(pa, "palm", ("palm",))
        if "start" in pa:
            palm = self._fixed3(pa["start"], ("palm", "start"), U.LENGTH)
            spec.palm = tuple(Q.of(v) for v in palm) if palm else spec.palm  # type: ignore[assignment]
        spec.bodies = tuple(b for b in (self._body(k, t) for k, t in self._array(data, "body")) if b)
        spec.mjcf = tuple(m for m in (self._mjcf(k, t) for k, t in self._array(data, "mjcf")) if m)
        spec.fingers = tuple(f for f in (self._finger(k, t) for k, t in self._array(data, "finger")) if f)
        names = self._unique("body", spec.body_names(), [b.span for b in spec.bodies])
        # bodies written with errors still have their name: no second error where they are named
        names = list(dict.fromkeys(names + [t["name"] for _, t in self._array(data, "body")
                                             if isinstance(t.get("name"), str)]))
        fingers = {f.name for f in spec.fingers}
        self._unique("finger", [f.name for f in spec.fingers], [f.span for f in spec.fingers])
        for b in spec.bodies:
            if b.parent is not None and b.parent not in names:
                k = [x.name for x in spec.bodies].index(b.name)
                c.err("C006", f"parent '{b.parent}' is not a body of this scene{did_you_mean(b.parent, names)}",
                      ("body", k, "parent"))
            if b.name in fingers:
                c.err("C009", f"body '{b.name}' has the name of a finger", ("body", [x.name for x in spec.bodies].index(b.name), "name"))
        spec.joints = tuple(j for j in (self._joint(k, t, names) for k, t in self._array(data, "joint")) if j)
        self._unique("joint", spec.joint_names(), [j.span for j in spec.joints])
        spec.faces = tuple(f for f in (self._face(k, t, names) for k, t in self._array(data, "face")) if f)
        self._unique("face", [f.id for f in spec.faces], [f.span for f in spec.faces])
        spec.cameras = tuple(x for x in (self._camera(k, t) for k, t in self._array(data, "camera")) if x)
        spec.lights = tuple(x for x in (self._light(k, t) for k, t in self._array(data, "light")) if x)
        known = {"bodies": names, "fingers": sorted(fingers), "joints": spec.joint_names()}
        ve = data.get("verdict", {})
        if "verdict" in data:
            self._keys(ve, "verdict", ("verdict",))
        if "success" in ve:
            spec.success = self._predicate(ve["success"], ("verdict", "success"), known)
        fails = []
        for k, t in self._array(data, "failure"):
            self._keys(t, "failure", ("failure", k))
            cls = self._name(t.get("class", "failed"), ("failure", k, "class"))
            pred = self._predicate(t["when"], ("failure", k, "when"), known) if "when" in t else None
            if cls and pred:
                fails.append(FailureSpec(cls, pred))
        spec.failures = tuple(fails)
        if "otherwise" in ve:
            spec.otherwise = self._name(ve["otherwise"], ("verdict", "otherwise")) or spec.otherwise
        fa = data.get("faults", {})
        self._keys(fa, "faults", ("faults",))
        if "bodies" in fa:
            v = fa["bodies"]
            if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
                c.err("C004", "'bodies' must be a list of body names", ("faults", "bodies"))
            else:
                for x in v:
                    if x not in [b.name for b in spec.bodies]:
                        c.err("C006", f"'{x}' is not a body of this scene{did_you_mean(x, names)}", ("faults", "bodies"))
                spec.fault_bodies = tuple(v)
        else:
            spec.fault_bodies = tuple(b.name for b in spec.bodies if b.free and b.parent is None)
        return spec

    def _unique(self, what: str, names: list[str], spans: list[Span | None]) -> list[str]:
        seen: set[str] = set()
        for k, n in enumerate(names):
            if n in seen:
                sp = spans[k] if k < len(spans) else None
                self.c.diags.append(error("C009", f"two {what}s named '{n}'", sp))
            seen.add(n)
        return names

    def _body(self, k: int, t: dict) -> BodySpec | None:
        p = ("body", k)
        self._keys(t, "body", p)
        name = self._name(t.get("name"), p + ("name",)) if "name" in t else None
        shape = self._str(t.get("shape"), p + ("shape",)) if "shape" in t else None
        if shape is not None and shape not in SHAPES:
            self.c._err("C009", f"unknown shape '{shape}'{did_you_mean(shape, SHAPES)}; shapes: {', '.join(SHAPES)}",
                       p + ("shape",))
            shape = None
        size: tuple[Q, ...] | None = ()
        counts = {"box": 3, "cylinder": 2, "capsule": 2, "sphere": 1, "mesh": (0,)}
        if shape and shape != "mesh":
            if "size" not in t:
                self.c._err("C003", f"a {shape} needs 'size'", p, value=False)
                size = None
            else:
                size = self._vec(t["size"], p + ("size",), U.LENGTH, counts[shape], positive=True)
        mesh = None
        if shape == "mesh":
            if "mesh" not in t:
                self.c._err("C003", "a mesh body needs 'mesh' (an STL or OBJ file beside the scene file)", p, value=False)
            else:
                mesh = self._file(t["mesh"], p + ("mesh",))
        elif "mesh" in t:
            self.c._err("C009", "'mesh' is for shape = \"mesh\"", p + ("mesh",), value=False)
        pos = self._vec(t["pos"], p + ("pos",), U.LENGTH) if "pos" in t else None
        euler = self._vec(t["euler"], p + ("euler",), U.ANGLE) if "euler" in t else ZERO3
        free = self._bool(t["free"], p + ("free",)) if "free" in t else False
        mass = self._q(t["mass"], p + ("mass",), U.MASS, positive=True) if "mass" in t else None
        fric = self._q(t["friction"], p + ("friction",), U.NONE, positive=True) if "friction" in t else Q.of(1.0)
        color = self._color(t["color"], p + ("color",)) if "color" in t else (0.6, 0.6, 0.6, 1.0)
        parent = self._name(t["parent"], p + ("parent",)) if "parent" in t else None
        scale = 1.0
        if "scale" in t:
            q = self._q(t["scale"], p + ("scale",), U.NONE, positive=True)
            scale = q.lo if q else 1.0
        if mass is not None and not free and parent is None and "mass" in t:
            pass  # a fixed body's mass does nothing; allowed (a lid's base)
        if None in (name, shape, size, pos, euler, free, fric, color) or (shape == "mesh" and mesh is None):
            return None
        return BodySpec(name, shape, size, pos, euler, bool(free), mass, fric, color, parent, mesh, scale,  # type: ignore[arg-type]
                        self.c.span(p + ("name",)))

    def _mjcf(self, k: int, t: dict) -> MjcfSpec | None:
        p = ("mjcf", k)
        self._keys(t, "mjcf", p)
        if ("file" in t) == ("xml" in t):
            self.c._err("C003", "[[mjcf]] needs 'file' (a file beside the scene file) or 'xml' (inline MJCF), one of them",
                       p, value=False)
            return None
        file = self._file(t["file"], p + ("file",)) if "file" in t else None
        xml = self._str(t["xml"], p + ("xml",)) if "xml" in t else None
        pos = self._vec(t["pos"], p + ("pos",), U.LENGTH) if "pos" in t else ZERO3
        prefix = self._str(t.get("prefix", ""), p + ("prefix",)) if "prefix" in t else ""
        if (file is None and xml is None) or pos is None or prefix is None:
            return None
        try:
            root = ET.parse(file).getroot() if file else ET.fromstring(xml or "")
        except (ET.ParseError, OSError) as exc:
            self.c._err("C007", f"the MJCF cannot be read: {exc}", p + ("file" if file else "xml",))
            return None
        wb = root.find("worldbody")
        bodies = tuple(prefix + b.get("name", "") for b in (wb.iter("body") if wb is not None else ()) if b.get("name"))
        joints = tuple(prefix + j.get("name", "") for j in root.iter("joint") if j.get("name"))
        return MjcfSpec(file, xml, pos, prefix, bodies, joints, self.c.span(p, value=False))

    def _joint(self, k: int, t: dict, bodies: list[str]) -> JointSpec | None:
        p = ("joint", k)
        self._keys(t, "joint", p)
        name = self._name(t["name"], p + ("name",)) if "name" in t else None
        body = self._name(t["body"], p + ("body",)) if "body" in t else None
        own = [b for b in bodies if "." not in b]
        if body is not None and body not in bodies:
            self.c._err("C006", f"'{body}' is not a body of this scene{did_you_mean(body, own)}", p + ("body",))
            body = None
        typ = self._str(t["type"], p + ("type",)) if "type" in t else None
        if typ is not None and typ not in JOINT_TYPES:
            self.c._err("C009", f"unknown joint type '{typ}'; types: hinge, slide", p + ("type",))
            typ = None
        axis = self._axis(t["axis"], p + ("axis",)) if "axis" in t else None
        pos = self._vec(t["pos"], p + ("pos",), U.LENGTH) if "pos" in t else None
        unit = U.ANGLE if typ == "hinge" else U.LENGTH
        rng = None
        if "range" in t and typ:
            r = self._vec(t["range"], p + ("range",), unit, 2)
            rng = (r[0], r[1]) if r else None
        torque = (1, 2, -2, 0)
        stiff_dim = U.dim_div(torque, U.ANGLE) if typ == "hinge" else U.STIFFNESS
        damp_dim = U.dim_div(torque, U.ANGULAR_VELOCITY) if typ == "hinge" else U.DAMPING
        fric_dim = torque if typ == "hinge" else U.FORCE
        vals = {}
        for key, dim in (("stiffness", stiff_dim), ("damping", damp_dim), ("friction", fric_dim), ("spring_ref", unit)):
            vals[key] = self._q(t[key], p + (key,), dim) if key in t and typ else Q.of(0.0)
        if None in (name, body, typ, axis) or None in vals.values() or ("pos" in t and pos is None):
            return None
        return JointSpec(name, body, typ, axis, pos, rng, vals["stiffness"], vals["damping"], vals["friction"],  # type: ignore[arg-type]
                         vals["spring_ref"], self.c.span(p + ("name",)))

    def _face(self, k: int, t: dict, bodies: list[str]) -> FaceSpec | None:
        p = ("face", k)
        self._keys(t, "face", p)
        fid = t.get("id")
        if fid is not None and (isinstance(fid, bool) or not isinstance(fid, (int, str))):
            self.c._err("C004", "'id' must be a number or a name", p + ("id",))
            fid = None
        body = self._name(t["body"], p + ("body",)) if "body" in t else None
        if body is not None and body not in bodies:
            self.c._err("C006", f"'{body}' is not a body of this scene{did_you_mean(body, bodies)}", p + ("body",))
            body = None
        side = self._str(t["side"], p + ("side",)) if "side" in t else None
        if side is not None and side not in SIDES:
            self.c._err("C009", f"'side' must be one of {', '.join(SIDES)}, not '{side}'", p + ("side",))
            side = None
        if None in (fid, body, side):
            return None
        return FaceSpec(str(fid), body, side, str(t.get("description", "")), self.c.span(p + ("id",)))  # type: ignore[arg-type]

    def _finger(self, k: int, t: dict) -> FingerSpec | None:
        p = ("finger", k)
        self._keys(t, "finger", p)
        name = self._name(t["name"], p + ("name",)) if "name" in t else None
        start3 = self._fixed3(t["start"], p + ("start",), U.LENGTH) if "start" in t else None
        start = tuple(Q.of(v) for v in start3) if start3 else None
        radius = self._q(t["radius"], p + ("radius",), U.LENGTH, positive=True) if "radius" in t else Q.of(0.006)
        fric = self._q(t["friction"], p + ("friction",), U.NONE, positive=True) if "friction" in t else Q.of(1.0)
        travel = self._q(t["travel"], p + ("travel",), U.LENGTH, positive=True) if "travel" in t else Q.of(0.15)
        if None in (name, start, radius, fric, travel):
            return None
        return FingerSpec(name, start, radius, fric, travel.lo, self.c.span(p + ("name",)))  # type: ignore[arg-type,union-attr]

    def _camera(self, k: int, t: dict) -> CameraSpec | None:
        p = ("camera", k)
        self._keys(t, "camera", p)
        name = self._name(t["name"], p + ("name",)) if "name" in t else None
        pos = self._fixed3(t["pos"], p + ("pos",), U.LENGTH) if "pos" in t else None
        at = self._fixed3(t["look_at"], p + ("look_at",), U.LENGTH) if "look_at" in t else None
        fovy = self._q(t["fovy"], p + ("fovy",), U.ANGLE, positive=True) if "fovy" in t else Q.of(math.radians(45))
        if name == "default":
            self.c._err("C009", "'default' is the camera every scene has; give this one another name", p + ("name",))
            return None
        if None in (name, pos, at, fovy):
            return None
        return CameraSpec(name, pos, at, math.degrees(fovy.lo))  # type: ignore[arg-type,union-attr]

    def _light(self, k: int, t: dict) -> LightSpec | None:
        p = ("light", k)
        self._keys(t, "light", p)
        pos = self._fixed3(t["pos"], p + ("pos",), U.LENGTH) if "pos" in t else None
        d = self._axis(t["dir"], p + ("dir",)) if "dir" in t else (0.0, 0.0, -1.0)
        diffuse = 0.7
        if "diffuse" in t:
            q = self._q(t["diffuse"], p + ("diffuse",), U.NONE)
            diffuse = q.lo if q else diffuse
        if pos is None or d is None:
            return None
        return LightSpec(pos, d, diffuse)

    def _predicate(self, v: Any, path: KeyPath, known: dict[str, list[str]]) -> Predicate | None:
        s = self._str(v, path, "a predicate such as \"rise(box) > 20 mm\"")
        if s is None:
            return None
        tree, problems = parse_predicate(s, known)
        for col, length, code, msg in problems:
            self.c._err(code, msg, path, offset=col, length=length)
        return None if problems else Predicate(s, tree, self.c.span(path))


def _tname(v: Any) -> str:
    return {bool: "true/false", int: "a number", float: "a number", str: "a string", list: "a list",
            dict: "a table"}.get(type(v), type(v).__name__)


def _unit(dim: U.Dim) -> str:
    return U.DIMENSION_NAMES.get(dim, ("", "N*m"))[1] or ("N*m/rad" if dim == (1, 2, -2, -1) else "")


# ---------------------------------------------------------------------- fitting a task
@record(kw_only=False)
class SceneOffer:
    """What a scene offers a task: its task faces (id -> outward normal) and fingers
    (names, or just how many: None means any)."""

    faces: dict[str, tuple[float, float, float]] | None = None
    fingers: tuple[str, ...] | None = None
    finger_count: int | None = None


def fit_problems(task: Any, offer: SceneOffer, scene_name: str) -> list[tuple[Any, str]]:
    """(span, message) per task face or finger the scene does not offer; [] when it fits."""
    out: list[tuple[Any, str]] = []
    if offer.faces is not None:
        for f in task.faces:
            fid = str(f.id) if not isinstance(f.id, str) else f.id
            have = offer.faces.get(fid)
            n = _normal(f)
            if have is None:
                known = ", ".join(offer.faces) or "none"
                out.append((f.span, f"scene '{scene_name}' has no task face {fid} (its faces: {known})"))
            elif n is not None:
                norm = math.sqrt(sum(x * x for x in n)) or 1.0
                if sum(a * b / norm for a, b in zip(n, have)) < 0.99:
                    out.append((f.span, f"task face {fid} has normal {_vec_text(n)}, but face {fid} of scene "
                                f"'{scene_name}' faces {_vec_text(have)}"))
    names = [f.name for f in task.fingers]
    if offer.fingers is not None:
        for f in task.fingers:
            if f.name not in offer.fingers:
                out.append((f.span, f"scene '{scene_name}' has no place for finger '{f.name}' (its fingers: "
                            f"{', '.join(offer.fingers) or 'none'})"))
    if offer.finger_count is not None and len(names) != offer.finger_count:
        sp = task.fingers[0].span if task.fingers else task.span
        out.append((sp, f"scene '{scene_name}' is for {offer.finger_count} fingers; the task has {len(names)}"))
    return out


def _normal(face: Any) -> tuple[float, ...] | None:
    """The numbers of a task face's normal (None when it is not three numbers)."""
    def num(e: Any) -> float | None:
        if getattr(e, "kind", None) == "number":
            return float(e.value)
        if getattr(e, "kind", None) == "neg":
            v = num(e.operand)
            return -v if v is not None else None
        return None
    items = getattr(getattr(face, "normal", None), "items", ())
    vals = [num(x) for x in items]
    return tuple(vals) if len(vals) == 3 and None not in vals else None  # type: ignore[arg-type]


def _vec_text(v: tuple[float, ...]) -> str:
    return "(" + ", ".join(f"{x:g}" for x in v) + ")"


def offer_of(spec: SceneSpec) -> SceneOffer:
    return SceneOffer({f.id: f.normal for f in spec.faces}, tuple(f.name for f in spec.fingers))
