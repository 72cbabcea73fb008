"""Fault injection for trial sweeps (``primdsl run --faults PROFILE``): sensor noise, bias and
dropped samples, fingertip slip, object pose and friction errors.

Profiles live in a TOML file (`DEFAULT_FILE`); `draw(profile, seed)` makes every random
quantity of a trial's faults from the seed alone, and the runner applies a draw through
`apply_scene`, `apply_hand` and `FaultyBackend`, none of which edits a scene or the
backend. docs/models.md ("Faults") has the details.
"""
from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import field
from pathlib import Path
from typing import Any, Callable

from ..records import record

DEFAULT_FILE = Path(__file__).with_name("faults.toml")
DEFAULT_PROFILE = "default"
FAULT_SEED = 0xFA17
_BLOCK = 1024  # ticks of sensor draws generated at a time
_MAX_FINGERS = 8  # bias rows drawn per trial (row k for the k-th finger of the hand)


class FaultError(ValueError):
    """A fault profile that does not exist or does not make sense."""


@record(kw_only=False)
class FaultProfile:
    """What a sweep injects; every field off by default. Units SI (see faults.toml)."""

    name: str
    description: str = ""
    sensor_noise: float = 0.0  # N, std per component per tick
    sensor_bias: float = 0.0  # N, per finger and component, uniform in [-b, b]
    dropout: float = 0.0  # probability a tick's reading repeats the previous one
    pose_error: tuple[float, float, float] = (0.0, 0.0, 0.0)  # m, per axis, uniform in [-e, e]
    friction_scale: tuple[float, float] = (1.0, 1.0)  # object friction factor, uniform
    tip_friction_scale: tuple[float, float] = (1.0, 1.0)  # fingertip friction factor, uniform
    slip_rate: float = 0.0  # events per second per used finger
    slip_duration: float = 0.02  # s
    slip_friction: float = 0.5  # friction factor during an event

    @property
    def sensors(self) -> bool:
        return self.sensor_noise > 0 or self.sensor_bias > 0 or self.dropout > 0

    @property
    def active(self) -> bool:
        """Whether the profile injects anything at all."""
        return (self.sensors or any(self.pose_error) or self.friction_scale != (1.0, 1.0)
                or self.tip_friction_scale != (1.0, 1.0) or self.slip_rate > 0)

    def check(self) -> "FaultProfile":
        """Raise `FaultError` for values out of range; return self."""
        bad = []
        if min(self.sensor_noise, self.sensor_bias, self.slip_rate, self.slip_duration) < 0:
            bad.append("noise, bias, slip rate and duration must not be negative")
        if not 0.0 <= self.dropout < 1.0:
            bad.append(f"dropout {self.dropout} must be in [0, 1)")
        if len(self.pose_error) != 3 or min(self.pose_error) < 0:
            bad.append("pose_error must be three non-negative numbers (m)")
        for key in ("friction_scale", "tip_friction_scale"):
            lo, hi = getattr(self, key)
            if not 0 < lo <= hi:
                bad.append(f"{key} must be [lo, hi] with 0 < lo <= hi")
        if not 0 <= self.slip_friction <= 1:
            bad.append("slip_friction must be in [0, 1]")
        if bad:
            raise FaultError(f"fault profile {self.name!r}: " + "; ".join(bad))
        return self

    def to_dict(self) -> dict[str, Any]:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()}


_FIELDS = {f.name for f in dataclasses.fields(FaultProfile)} - {"name"}
_TUPLES = {"pose_error": 3, "friction_scale": 2, "tip_friction_scale": 2}


def load_profiles(path: str | Path | None = None) -> dict[str, FaultProfile]:
    """Every profile of a fault file (default: the shipped `DEFAULT_FILE`), by name."""
    p = Path(path) if path is not None else DEFAULT_FILE
    try:
        raw = tomllib.loads(p.read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise FaultError(f"{p}: {exc}") from exc
    tables = raw.get("profiles")
    if not isinstance(tables, dict) or not tables:
        raise FaultError(f"{p}: no [profiles.NAME] tables")
    out: dict[str, FaultProfile] = {}

    def build(name: str, chain: tuple[str, ...] = ()) -> FaultProfile:
        if name in out:
            return out[name]
        if name in chain:
            raise FaultError(f"{p}: profile {name!r} is its own base")
        t = tables.get(name)
        if not isinstance(t, dict):
            raise FaultError(f"{p}: no profile {name!r}")
        unknown = set(t) - _FIELDS - {"base"}
        if unknown:
            raise FaultError(f"{p}: profile {name!r}: unknown keys {sorted(unknown)}; known: {sorted(_FIELDS)}")
        base = build(t["base"], chain + (name,)) if "base" in t else FaultProfile(name)
        vals: dict[str, Any] = {}
        for k, v in t.items():
            if k == "base":
                continue
            if k in _TUPLES:
                if not isinstance(v, list) or len(v) != _TUPLES[k]:
                    raise FaultError(f"{p}: profile {name!r}: {k} needs {_TUPLES[k]} numbers")
                v = tuple(float(x) for x in v)
            elif k != "description":
                v = float(v)
            vals[k] = v
        if "description" not in vals and "base" in t:
            vals["description"] = f"{base.description} (from {t['base']})"
        prof = dataclasses.replace(base, name=name, **vals).check()
        out[name] = prof
        return prof

    for name in tables:
        build(name)
    return out


def get_profile(name: str | None, path: str | Path | None = None) -> FaultProfile | None:
    """The named profile (None for None or ``none``); `FaultError` names the known ones."""
    if name is None:
        return None
    profiles = load_profiles(path)
    if name not in profiles:
        raise FaultError(f"unknown fault profile {name!r}; known: {', '.join(profiles)}")
    prof = profiles[name]
    return prof if prof.active else None


# ---------------------------------------------------------------------- per trial
@record(frozen=False, kw_only=False)
class FaultDraw:
    """One trial's faults (see the module docstring); `counts` fill in as the trial runs."""

    profile: FaultProfile
    seed: int
    pose: tuple[float, float, float]
    friction: float
    tip_friction: float
    bias: list[tuple[float, float, float]]  # row k: the k-th finger of the hand
    sensor_seq: Any  # numpy SeedSequence of the per-tick stream
    slip_seq: Any  # numpy SeedSequence of the slip schedule
    applied: dict[str, Any] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=lambda: {"dropped": 0, "slips": 0})
    finger_bias: dict[str, list[float]] = field(default_factory=dict)

    def record(self) -> dict[str, Any]:
        """What the per-trial JSON carries under ``faults``."""
        r = lambda v: round(float(v), 6)  # noqa: E731
        return {"profile": self.profile.name, "pose_error": [r(v) for v in self.pose],
                "friction_scale": r(self.friction), "tip_friction_scale": r(self.tip_friction),
                "bias": {f: [r(v) for v in b] for f, b in self.finger_bias.items()},
                "applied": self.applied, **self.counts}


def draw(profile: FaultProfile, seed: int) -> FaultDraw:
    """The faults of trial `seed` under `profile` (a pure function of the two)."""
    import numpy as np

    static, sensor, slip = np.random.SeedSequence([FAULT_SEED, int(seed)]).spawn(3)
    rng = np.random.default_rng(static)
    pe = np.asarray(profile.pose_error, float)
    pose = tuple(float(v) for v in rng.uniform(-1.0, 1.0, 3) * pe)
    fr = float(rng.uniform(*profile.friction_scale))
    tf = float(rng.uniform(*profile.tip_friction_scale))
    bias = [tuple(float(v) for v in row) for row in rng.uniform(-1.0, 1.0, (_MAX_FINGERS, 3)) * profile.sensor_bias]
    return FaultDraw(profile, int(seed), pose, fr, tf, bias, sensor, slip)  # type: ignore[arg-type]


def _cap_adapter(scene: Any, d: FaultDraw) -> dict[str, Any]:
    p = scene.params
    off = tuple(a + b for a, b in zip(p.offset, d.pose))
    scene.params = dataclasses.replace(p, offset=off, friction=p.friction * d.friction)
    return {"offset": [round(v, 6) for v in off], "friction": round(scene.params.friction, 6)}


def _towel_adapter(scene: Any, d: FaultDraw) -> dict[str, Any]:
    p = scene.params
    scene.params = dataclasses.replace(p, dx=p.dx + d.pose[0], dz=p.dz + d.pose[2], friction=p.friction * d.friction)
    q = scene.params
    return {"dx": round(q.dx, 6), "dz": round(q.dz, 6), "friction": round(q.friction, 6)}


#: scene name -> how its pose and friction are changed (through its parameters)
SCENE_ADAPTERS: dict[str, Callable[[Any, FaultDraw], dict[str, Any]]] = {
    "childproof_bottle": _cap_adapter,
    "towel_stack": _towel_adapter,
}


def apply_scene(scene_name: str, scene: Any, d: FaultDraw) -> Any:
    """Apply the draw's pose error and friction change to a scene before it is built."""
    adapter = SCENE_ADAPTERS.get(scene_name)
    if adapter is None and hasattr(scene, "apply_faults"):  # a data scene: its own bodies
        adapter = lambda s, dr: s.apply_faults(dr.pose, dr.friction)  # noqa: E731
    if adapter is not None and (any(d.pose) or d.friction != 1.0):
        d.applied.update(adapter(scene, d))
    return scene


def apply_hand(hand: Any, d: FaultDraw) -> Any:
    """The `SimHand` with its fingertips' friction scaled by the draw."""
    if d.tip_friction == 1.0:
        return hand
    fingers = tuple(dataclasses.replace(f, friction=f.friction * d.tip_friction) for f in hand.fingers)
    return dataclasses.replace(hand, fingers=fingers)


# ---------------------------------------------------------------------- the backend
class FaultyBackend:
    """A backend that injects a `FaultDraw`'s sensor faults and fingertip slip; every
    other attribute is the wrapped backend's (see the module docstring)."""

    def __init__(self, inner: Any, d: FaultDraw) -> None:
        import numpy as np

        self._np = np
        self.inner, self.draw = inner, d
        prof = d.profile
        self._sensors = prof.sensors
        hand_fingers = [f.name for f in inner.hand.fingers]
        infos = {f.name: f for f in inner.fingers()}
        self._sensing = [f for f in hand_fingers if f in infos and infos[f].force_sensing]
        self._row = {f: hand_fingers.index(f) for f in self._sensing}
        for f in self._sensing:
            d.finger_bias[f] = list(d.bias[self._row[f] % len(d.bias)])
        self._reading: dict[str, tuple[float, float, float]] = {}
        self._srng = np.random.default_rng(d.sensor_seq)
        self._block_noise: list[Any] = []
        self._block_drop: list[Any] = []
        self._block_base = 0
        self._tick = 0
        # slip: per used finger with a tip geom
        self._slip_rng = np.random.default_rng(d.slip_seq)
        self._slip: dict[str, list[float]] = {}  # finger -> [next start, end or -1]
        self._slip_geom: dict[str, tuple[int, float, int, float]] = {}
        if prof.slip_rate > 0:
            self._setup_slip(infos)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)

    # ----------------------------------------------------------- slip
    def _setup_slip(self, infos: dict[str, Any]) -> None:
        m = self.inner.model
        prio = m.geom_priority
        top = int(prio.max()) + 1
        for f, gname in self.inner.layout.tip_geoms.items():
            if f not in infos:
                continue
            g = m.geom(gname).id
            own = int(prio[g])
            above = [i for i in range(m.ngeom) if int(prio[i]) > own]
            mu = max((float(m.geom_friction[i, 0]) for i in above), default=float(m.geom_friction[g, 0]))
            self._slip_geom[f] = (g, float(m.geom_friction[g, 0]), own, mu)
            self._slip[f] = [self._next_gap(), -1.0]
        self._top_priority = top

    def _next_gap(self) -> float:
        return float(self._slip_rng.exponential(1.0 / self.draw.profile.slip_rate))

    def _update_slip(self) -> None:
        t = self.inner.time()
        m = self.inner.model
        prof = self.draw.profile
        for f, ev in self._slip.items():
            g, mu_own, own, mu = self._slip_geom[f]
            if ev[1] >= 0.0 and t >= ev[1]:  # the event ends
                m.geom_priority[g] = own
                m.geom_friction[g, 0] = mu_own
                ev[0], ev[1] = ev[1] + self._next_gap(), -1.0
            if ev[1] < 0.0 and t >= ev[0]:  # an event starts
                m.geom_priority[g] = self._top_priority
                m.geom_friction[g, 0] = mu * prof.slip_friction
                ev[1] = t + prof.slip_duration
                self.draw.counts["slips"] += 1

    # ----------------------------------------------------------- sensors
    def _refresh(self) -> None:
        """This tick's reading of every sensing finger (see the module docstring)."""
        row = self._tick - self._block_base
        if not 0 <= row < len(self._block_noise):  # plain lists: cheaper to index per tick
            n = len(self._sensing)
            self._block_noise = self._srng.normal(0.0, self.draw.profile.sensor_noise, (_BLOCK, n, 3)).tolist()
            self._block_drop = self._srng.random((_BLOCK, n)).tolist()
            self._block_base, row = self._tick, 0
        p = self.draw.profile.dropout
        noise, drop = self._block_noise[row], self._block_drop[row]
        reading, bias, force = self._reading, self.draw.finger_bias, self.inner.force
        for k, f in enumerate(self._sensing):
            if drop[k] < p and f in reading:
                self.draw.counts["dropped"] += 1
                continue
            raw = force(f)
            b, nz = bias[f], noise[k]
            reading[f] = (raw[0] + b[0] + nz[0], raw[1] + b[1] + nz[1], raw[2] + b[2] + nz[2])

    # ----------------------------------------------------------- protocol
    def start(self) -> None:
        self.inner.start()
        if self._sensors:
            self._refresh()

    def step(self) -> None:
        if self._slip:
            self._update_slip()
        self.inner.step()
        self._tick += 1
        if self._sensors:
            self._refresh()

    def force(self, finger: str) -> tuple[float, float, float]:
        r = self._reading.get(finger) if self._sensors else None
        return r if r is not None else self.inner.force(finger)


def wrap(backend: Any, d: FaultDraw | None) -> Any:
    """The backend the program runs on: `backend` itself when nothing is injected there."""
    if d is None or not (d.profile.sensors or d.profile.slip_rate > 0):
        return backend
    return FaultyBackend(backend, d)
