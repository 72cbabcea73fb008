"""The trial runner of ``primdsl run``: a compiled task on a hand profile in a MuJoCo scene.

`plan(task, hand, scene)` does everything that needs no physics (no mujoco, no numpy):
load and check the task, map its fingers onto the hand, compile, find the scene; a plan
that cannot run says why (`Plan.problem`). `run_trial(plan, seed)` runs one trial, a pure
function of the plan and the seed, and classifies it (docs/reliability.md). `Summary`
sums trials up with a 95 % Wilson interval. Running many trials, on an engine, into
``--out DIR``: `primdsl.sim.sweep`.
"""
from __future__ import annotations

import json
import math
import time
import traceback
from collections import Counter
from dataclasses import field
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any, Callable

from primdsl.records import record
from primdsl.sim.hands import HandSpec, Mapping, hand_spec, load_hand, sim_mapping
from primdsl.sim.scenes import Mark, SceneEntry, find

if TYPE_CHECKING:  # pragma: no cover
    from primdsl.loader import Document
    from primdsl.lower.program import Program
    from primdsl.sim.faults import FaultProfile

WALL_LIMIT = 60.0  # s of wall time per trial
MAX_TIME = 300.0  # s of simulated time per trial
Z95 = 1.959963984540054
#: failure classes that do not say what went wrong with the task (`Summary.unclassified`)
UNCLASSIFIED = frozenset({"harness_error", "verdict_error", "physics_failure"})


def simulator_version() -> str:
    """``"mujoco X.Y.Z"``: the installed MuJoCo, read from its metadata (no import)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return f"mujoco {version('mujoco')}"
    except PackageNotFoundError:  # pragma: no cover - a core dependency
        return "mujoco (version unknown)"


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of k successes in n trials ((0, 1) when n == 0)."""
    if n <= 0:
        return (0.0, 1.0)
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, mid - half), min(1.0, mid + half))


# ---------------------------------------------------------------------- the plan
@record(frozen=False, kw_only=False)
class Plan:
    """What `plan` found; `problem` is None exactly when trials can run."""

    path: str
    doc: "Document | None"
    hand_path: str
    program: "Program | None" = None
    mapping: Mapping | None = None
    spec: HandSpec | None = None
    scene: SceneEntry | None = None
    diagnostics: list[Any] = field(default_factory=list)
    problem: str | None = None  # 'task', 'hand', 'infeasible', 'scene', 'program'
    message: str = ""
    overrides: tuple[str, ...] = ()  # the --set NAME=VALUE the task was loaded with
    #: how the hand is simulated: articulated (an MJCF model's own bodies) or the rig;
    #: `plan`'s keyword options (workers rebuild the plan with them)
    options: dict[str, Any] = field(default_factory=dict)
    simulated: dict[str, Any] = field(default_factory=dict)  # the JSON's "simulated_hand"

    @property
    def task(self) -> str:
        return self.doc.task.name if self.doc is not None and self.doc.task is not None else Path(self.path).stem

    @property
    def hand(self) -> str:
        return self.mapping.hand if self.mapping is not None else Path(self.hand_path).stem


def plan(task: "str | Path | Document", hand: str | Path, scene: str | None = None, *,
         overrides: "tuple[str, ...] | list[str]" = (), rig: bool = False, tip_sensors: bool = False) -> Plan:
    """Check, map, compile and find the scene; never imports mujoco (for a .toml hand).

    `overrides`: ``NAME=VALUE`` parameter values (``--set``) for a task given by path
    (a `Document` was loaded with its own). An MJCF hand (``.xml``) is simulated as the
    model's own articulated bodies (`primdsl.sim.articulated`) unless `rig`;
    `tip_sensors` adds a fingertip force sensor to every finger that has none (the
    profile the analysis sees says so)."""
    from primdsl import api
    from primdsl.sim.articulated.simulated import is_model, sensor_finger_names, simulated_profile

    doc = api.load(task, overrides=overrides) if isinstance(task, (str, Path)) else task
    p = Plan(str(doc.path), doc, str(hand), options={"rig": rig, "tip_sensors": tip_sensors})
    p.overrides = tuple(s.text for s in doc.sources.values() if s.path.startswith("<--set "))
    if not doc.ok:
        p.problem, p.message, p.diagnostics = "task", f"{doc.path} has errors", list(doc.errors)
        return p
    try:
        profile = load_hand(hand)
    except Exception as exc:  # ProfileError, and OSError from MJCF import
        p.problem, p.message = "hand", str(exc)
        return p
    articulated = is_model(hand) and not rig
    sensed = sensor_finger_names(profile) if tip_sensors else []
    if articulated or tip_sensors:
        profile = simulated_profile(profile, tip_sensors=tip_sensors, arm=articulated)
    p.options["articulated"] = articulated
    p.simulated = {"kind": "articulated" if articulated else "rig",
                   "model": str(hand) if articulated else None,
                   "joints": sum(len(f.joints) for f in profile.fingers) if articulated else None,
                   "added_sensors": [f"tip force sensor on {f}" for f in sensed]}
    p.mapping = sim_mapping(doc, profile)
    if not p.mapping.feasible:
        p.problem = "infeasible"
        p.message = f"{p.task} is not feasible on {p.mapping.hand}"
        return p
    name = scene or doc.task.scene
    if not name:
        p.problem, p.message = "scene", f"{doc.path} names no scene; give --scene"
        return p
    if not _find_scene(p, doc, name, from_task=not scene):
        return p
    program, diags = api.lower_document(doc, hand=profile)  # checked against the hand too
    p.diagnostics = list(diags)
    if program is None:
        p.problem, p.message = "program", f"{doc.path} does not compile"
        return p
    p.program = program
    p.spec = hand_spec(profile, p.mapping.mapping or {}, list(program.fingers), p.mapping.requirements)
    if sensed:  # the added sensors as the mapping uses them
        used = set((p.mapping.mapping or {}).values())
        p.simulated["added_sensors"] = [x for x in p.simulated["added_sensors"] if x.rsplit(" ", 1)[-1] in used]
    return p


def _find_scene(p: Plan, doc: "Document", name: str, from_task: bool) -> bool:
    """Set `p.scene` from a scene name or file (a task's is relative to the task file), or
    the plan's problem: an unknown scene, a scene file with errors, a task that does not
    fit the scene's faces and fingers (`primdsl.sim.scenes.spec.fit_problems`)."""
    from primdsl.diagnostics import error
    from primdsl.sim.scenes import SceneFileError, is_file, names
    from primdsl.sim.scenes.spec import fit_problems

    base = Path(doc.path).parent if from_task else None
    try:
        p.scene = find(name, base)
    except SceneFileError as exc:
        p.problem, p.message, p.diagnostics = "scene", f"the scene file {name} has errors", list(exc.diagnostics)
        if exc.source is not None:
            doc.sources[exc.path] = exc.source
        return False
    if p.scene is None:
        where = f" (relative to {base})" if base is not None and not Path(name).is_absolute() else ""
        p.problem = "scene"
        p.message = (f"scene file {name!r} not found{where}" if is_file(name)
                     else f"unknown scene {name!r}; known: {', '.join(names())}")
        return False
    problems = fit_problems(doc.task, p.scene.offer, p.scene.name)
    if problems:
        p.problem = "scene"
        p.message = f"{p.task} does not fit scene {p.scene.name!r}: no trial was run"
        p.diagnostics = [error("C010", msg, span) for span, msg in problems]
        return False
    return True


# ---------------------------------------------------------------------- a trial
@record(frozen=False, kw_only=False)
class TrialResult:
    """One trial. `failure` is its class (None on success); `state`/`where` point at the
    program state (and source line) the program ended in when the program failed."""

    seed: int
    success: bool
    failure: str | None
    sim_s: float
    wall_s: float
    physics_s: float = 0.0  # wall seconds inside mj_step
    run_s: float = 0.0  # wall seconds of run_program (the episode; building the model excluded)
    state: str | None = None
    where: str | None = None
    program_failure: str | None = None
    physics: str | None = None  # the verdict's class (None: the physics says success)
    detail: str = ""
    measures: dict[str, float] = field(default_factory=dict)
    values: dict[str, float] = field(default_factory=dict)
    entered: dict[str, int] = field(default_factory=dict)  # program state -> times entered
    marks: list[Mark] = field(default_factory=list)
    lift_tests: list[dict[str, Any]] = field(default_factory=list)
    series: dict[str, Any] | None = None  # per tick readings, when recorded
    faults: dict[str, Any] | None = None  # what `--faults` injected (FaultDraw.record())
    unseen: list[dict[str, Any]] | None = None  # articulated: contacts no sensor saw, by body

    def to_dict(self) -> dict[str, Any]:
        """Stable keys first: seed, success, failure, sim_s, wall_s."""
        return {
            "seed": self.seed, "success": self.success, "failure": self.failure,
            "sim_s": round(self.sim_s, 4), "wall_s": round(self.wall_s, 4),
            "state": self.state, "where": self.where, "program_failure": self.program_failure,
            "physics": self.physics, "detail": self.detail, "physics_s": round(self.physics_s, 4),
            "run_s": round(self.run_s, 4),
            "measures": {k: _num(v) for k, v in self.measures.items()},
            **({"lift_tests": [{**e, "t": _num(e["t"]), "values": {k: _num(v) for k, v in e["values"].items()}}
                               for e in self.lift_tests]} if self.lift_tests else {}),
            **({"faults": self.faults} if self.faults is not None else {}),
            **({"unseen_contacts": self.unseen} if self.unseen is not None else {}),
        }


    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "TrialResult":
        """A result read back from `to_dict`'s JSON (a journal of ``--out DIR``): what the
        JSON holds (no marks or series)."""
        nan = math.nan
        return cls(seed=int(d["seed"]), success=bool(d["success"]), failure=d.get("failure"),
                   sim_s=float(d.get("sim_s") or 0.0), wall_s=float(d.get("wall_s") or 0.0),
                   physics_s=float(d.get("physics_s") or 0.0), run_s=float(d.get("run_s") or 0.0),
                   state=d.get("state"), where=d.get("where"), program_failure=d.get("program_failure"),
                   physics=d.get("physics"), detail=d.get("detail") or "",
                   measures={k: (nan if v is None else v) for k, v in (d.get("measures") or {}).items()},
                   lift_tests=list(d.get("lift_tests") or []), faults=d.get("faults"))


def _num(v: float) -> float | None:
    return round(v, 6) if isinstance(v, float) and math.isfinite(v) else (v if not isinstance(v, float) else None)


class _Recorder:
    """The interpreter's on_tick hook: a `Mark` at every state entry, and per tick readings
    when `series` is asked for.

    The series' forces are what the program sensed in that tick (the interpreter's
    per-tick cache) and, for a finger the program did not read, the noise-free contact
    sensor: recording never calls `force()` itself, so a recorded trial draws the same
    sensor noise as an unrecorded one and ends the same way."""

    def __init__(self, kit_mod: Any, scene: Any, backend: Any, fingers: list[str], series: bool) -> None:
        self.kit, self.scene, self.be = kit_mod, scene, backend
        self.marks: list[Mark] = []
        self.last: str | None = None
        self.fingers = fingers
        self.series: dict[str, Any] | None = None
        self._adr: dict[str, int | None] = {}
        if series:
            self.series = {"fingers": fingers, "t": [], "state": [],
                           "force": {f: [] for f in fingers}, "position": {f: [] for f in fingers}}
            sensors = getattr(getattr(backend, "layout", None), "tip_sensors", {})
            sensing = {f.name: f.force_sensing for f in backend.fingers()}
            for f in fingers:
                s = sensors.get(f)
                self._adr[f] = (int(backend.model.sensor(s).adr[0]) + 1) if s and sensing.get(f) else None

    def _raw_force(self, f: str) -> tuple[float, float, float]:
        a = self._adr.get(f)
        if a is None:
            return (0.0, 0.0, 0.0)
        return tuple(float(v) for v in self.be.data.sensordata[a:a + 3])  # type: ignore[return-value]

    def __call__(self, it: Any) -> None:
        name = it.cur.name
        if name != self.last:
            self.last = name
            self.marks.append(Mark(it.t, name, self.kit.truth(self.scene, self.be), dict(it.values)))
        s = self.series
        if s is not None:
            sensed = getattr(it, "_fcache", {})
            s["t"].append(it.t)
            s["state"].append(name)
            for f in self.fingers:
                v = sensed.get(f)
                s["force"][f].append(v if v is not None else self._raw_force(f))
                s["position"][f].append(self.be.position(f))


def _both(first: Callable[[Any], None], second: Callable[[Any], None]) -> Callable[[Any], None]:
    def hook(it: Any) -> None:
        first(it)
        second(it)
    return hook


def run_trial(p: Plan, seed: int, *, wall_limit: float = WALL_LIMIT, max_time: float = MAX_TIME,
              view: bool = False, trace: IO[str] | None = None, record: bool = False,
              control_period: float = 0.001, faults: "FaultProfile | None" = None,
              capture: Any = None) -> TrialResult:
    """Run trial `seed` of a runnable plan; see the module docstring. Never raises for
    what happens inside the trial. `faults`: a profile of `primdsl.sim.faults`, drawn
    for this seed and applied to the scene, the hand and the backend the program runs on."""
    if p.problem is not None or p.program is None or p.spec is None or p.scene is None:
        raise ValueError(f"the plan cannot run: {p.message}")
    t0 = time.perf_counter()
    be = None
    fd = None
    try:
        from primdsl.runtime.interpreter import run_program
        from primdsl.sim.backend import MujocoBackend

        k = p.scene.kit()
        scene = k.make_scene(seed)
        hand = k.make_hand(p.spec)
        if faults is not None and faults.active:
            from primdsl.sim import faults as F

            fd = F.draw(faults, seed)
            scene = F.apply_scene(p.scene.name, scene, fd)
            hand = F.apply_hand(hand, fd)
        hook = None
        if trace is not None:
            def hook(rec: dict, _out: IO[str] = trace, _seed: int = seed) -> None:
                _out.write(json.dumps({"seed": _seed, **rec}) + "\n")
        if p.options.get("articulated"):
            from primdsl.sim.articulated.backend import ArticulatedBackend

            joints = {f.name: f.joints for f in p.mapping.profile.fingers} if p.mapping else {}
            be = ArticulatedBackend(scene, hand, p.hand_path, joints, seed, control_period=control_period,
                                    view=view, realtime=view, trace=hook, time_physics=True,
                                    tip_sensors=bool(p.options.get("tip_sensors")), plane=p.program.plane)
        else:
            be = MujocoBackend(scene, hand, seed, control_period=control_period, view=view, realtime=view,
                               trace=hook, time_physics=True)
        unseen = getattr(be, "unseen_contacts", None)
        cause = getattr(be, "failure_cause", None)
        if fd is not None:
            from primdsl.sim.faults import wrap

            be = wrap(be, fd)  # the program senses (and slips) through the faults
        rec = _Recorder(k, scene, be, list(p.program.fingers), record)
        on_tick: Callable[[Any], None] = rec
        if capture is not None:  # pictures of this trial (primdsl.sim.pictures.Capture)
            capture.attach(be)
            on_tick = _both(rec, capture.tick)
        result = run_program(p.program, be, on_tick=on_tick, wall_limit=wall_limit, max_time=max_time)
        fault = result.failure in ("simulation_unstable", "backend_fault")
        if not fault:
            try:
                for _ in range(int(round(k.VERDICT_SETTLE / be.control_period))):
                    be.step()
            except Exception as exc:  # a BackendFault while holding: judge what is there
                result.message = result.message or f"while holding for the verdict: {exc}"
        try:
            verdict = k.judge(scene, be, p.program, result, rec.marks)
        except Exception as exc:  # e.g. a state left unreadable by a blow-up
            from primdsl.sim.scene import Verdict

            verdict = Verdict(False, "verdict_error", {}, f"the verdict failed: {type(exc).__name__}: {exc}")
        if capture is not None:
            capture.finish(verdict)
        if verdict.failure in k.OVERRIDES:
            cls: str | None = verdict.failure
        elif not result.success:
            cls = result.failure
        elif not verdict.success:
            cls = verdict.failure or "physics_failure"
        else:
            cls = None
        extra = ""
        if cls is not None and cls not in k.OVERRIDES and cls not in ("time_limit", "wall_limit") \
                and cause is not None:  # articulated: what the hand did
            found = cause()
            if found is not None:
                cls, extra = found[0], f"{found[1]} (the program: {result.failure or 'goal'})"
        tr = TrialResult(
            seed=seed, success=cls is None, failure=cls, sim_s=result.time, wall_s=time.perf_counter() - t0,
            physics_s=be.physics_wall, run_s=result.wall,
            state=result.state if not result.success else None,
            where=str(result.span) if not result.success and result.span else None,
            program_failure=result.failure, physics=None if verdict.success else verdict.failure,
            detail="; ".join(x for x in (verdict.detail, result.message, extra) if x),
            measures=dict(verdict.measures), values=dict(result.values),
            entered=dict(Counter(m.state for m in rec.marks)), marks=rec.marks, series=rec.series,
            faults=fd.record() if fd is not None else None,
            unseen=unseen() if unseen is not None else None,
        )
        log = getattr(k, "lift_test_log", None)
        if log is not None:
            tr.lift_tests = log(p.program, rec.marks)
        return tr
    except Exception as exc:
        if capture is not None:
            capture.close()
            if type(exc).__name__ == "RenderError":
                raise
        tb = traceback.extract_tb(exc.__traceback__)[-1]
        return TrialResult(seed=seed, success=False, failure="harness_error",
                           sim_s=be.time() if be is not None else 0.0, wall_s=time.perf_counter() - t0,
                           detail=f"{type(exc).__name__}: {exc} ({Path(tb.filename).name}:{tb.lineno})",
                           faults=fd.record() if fd is not None else None)


# ---------------------------------------------------------------------- a sweep
@record(frozen=False, kw_only=False)
class Summary:
    task: str
    hand: str
    scene: str
    seed: int
    results: list[TrialResult]
    params: dict[str, Any] = field(default_factory=dict)  # the program's parameters, SI
    program: "Program | None" = None
    faults: str | None = None  # the fault profile's name (None: no faults)
    frames: dict[str, Any] = field(default_factory=dict)  # the first trial's stills and video (`Capture.record`)
    jobs: int = 1  # processes the trials ran in
    elapsed: float = 0.0  # wall seconds of the trials run now
    engine: str = "local"
    overrides: tuple[str, ...] = ()  # --set NAME=VALUE
    resumed: int = 0  # trials read back from --out DIR, not run now
    interrupted: bool = False  # stopped (Ctrl-C) before every trial finished
    planned: int = 0  # trials asked for (0: as many as there are results)
    simulated_hand: dict[str, Any] = field(default_factory=dict)  # `Plan.simulated`
    #: the physics the trials ran on, ``"mujoco 4.2.0"`` (this process's; outcomes change
    #: between MuJoCo releases, so a result is quoted with it)
    simulator: str = field(default_factory=simulator_version)

    @property
    def trials(self) -> int:
        return len(self.results)

    @property
    def ran(self) -> int:
        """Trials run now (not read back from a journal)."""
        return self.trials - self.resumed

    @property
    def successes(self) -> int:
        return sum(r.success for r in self.results)

    @property
    def failures(self) -> dict[str, int]:
        return dict(sorted(Counter(r.failure for r in self.results if not r.success).items(),
                           key=lambda kv: (-kv[1], kv[0] or "")))

    def unclassified(self) -> list[TrialResult]:
        """Failed trials whose class says only that something went wrong around the trial
        (`UNCLASSIFIED`); every other failure names its cause and, for a failure of the
        program, its state and source line."""
        return [r for r in self.results if not r.success and (r.failure in UNCLASSIFIED or r.failure is None)]

    def mean(self, key: str) -> float:
        return sum(getattr(r, key) for r in self.results) / len(self.results) if self.results else 0.0

    @property
    def overhead_ratio(self) -> float:
        """Wall time of the episodes (`run_program`) over the time spent in mj_step during
        them (1.0 = no controller overhead)."""
        ph = sum(r.physics_s for r in self.results)
        return sum(r.run_s for r in self.results) / ph if ph > 0 else math.nan

    def to_dict(self, *, trials: bool = True) -> dict[str, Any]:
        """The stable JSON of ``primdsl run --format json`` (extra keys may follow)."""
        n, k = self.trials, self.successes
        lo, hi = wilson(k, n)
        out: dict[str, Any] = {
            "task": self.task, "hand": self.hand, "trials": n, "successes": k,
            "success_rate": round(k / n, 6) if n else 0.0, "ci95": [round(lo, 6), round(hi, 6)],
            "failures": self.failures, "wall_s_per_trial": round(self.mean("wall_s"), 4),
            "sim_s_per_trial": round(self.mean("sim_s"), 4),
            "scene": self.scene, "seed": self.seed,
            "physics_s_per_trial": round(self.mean("physics_s"), 4),
            "overhead_ratio": _num(self.overhead_ratio),
            "faults": self.faults or "none", "jobs": self.jobs, "elapsed_s": round(self.elapsed, 3),
            "trials_per_s": round(self.ran / self.elapsed, 4) if self.elapsed > 0 else None,
            "engine": self.engine, "set": list(self.overrides), "resumed": self.resumed,
            "interrupted": self.interrupted, "planned": self.planned or n,
            "simulated_hand": self.simulated_hand, "simulator": self.simulator,
        }
        if self.frames:
            out.update(self.frames)
        if trials:
            out["results"] = [r.to_dict() for r in self.results]
        return out
