"""Engines: where trials run. `ENGINES` maps a name to its module; `open_engine` starts one.

An engine runs `Job`s (a `TrialSpec`, a seed, whether to record) and calls back with each
`TrialResult` as it finishes; a trial is a pure function of its spec and seed, so every
engine gives the same results. ``local``: worker processes on this machine (in-process
for one worker); ``ray``: Ray actors, on a local Ray or an existing cluster (extra
``[ray]``). The trial runner (`primdsl.sim.run`) does not import this package.
"""
from __future__ import annotations

import hashlib
import os
import sys
from dataclasses import field
from importlib import import_module
from typing import TYPE_CHECKING, Any, Callable, Hashable, Protocol, Sequence

from ...records import record

if TYPE_CHECKING:  # pragma: no cover
    from primdsl.sim.faults import FaultProfile
    from primdsl.sim.run import Plan, TrialResult

#: engine name -> module with `open(workers, **options) -> Engine`
ENGINES: dict[str, str] = {
    "local": "primdsl.sim.engines.local",
    "ray": "primdsl.sim.engines.ray",
}


class EngineError(RuntimeError):
    """The trials cannot run (a worker cannot build its plan, workers keep dying, no cluster)."""


class MissingExtra(EngineError):
    """An engine whose optional extra is not installed."""

    def __init__(self, extra: str, module: str) -> None:
        super().__init__(f"--engine {extra} needs {module}, which is not installed: pip install 'primdsl[{extra}]'")
        self.extra, self.module = extra, module


@record(kw_only=False)
class TrialSpec:
    """Everything a worker needs to build its own plan (picklable: strings, the fault
    profile, the limits; no `Document`)."""

    task_path: str
    task_text: str | None  # the source the parent's plan was built from (None: read the path)
    hand: str
    scene: str | None
    faults: "FaultProfile | None" = None
    overrides: tuple[str, ...] = ()  # --set NAME=VALUE
    limits: tuple[tuple[str, float], ...] = ()  # wall_limit, max_time, control_period of run_trial
    init: str | None = None  # "module:function" called first in every worker (tests, instrumentation)
    sys_path: tuple[str, ...] = ()
    plan_options: tuple[tuple[str, Any], ...] = ()  # `Plan.options` (rig, tip_sensors)
    key: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        if not self.key:
            text = repr((self.task_path, self.task_text, self.hand, self.scene, self.faults, self.overrides,
                         self.limits, self.init, self.plan_options))
            object.__setattr__(self, "key", hashlib.sha1(text.encode("utf-8")).hexdigest()[:16])


def spec_of(p: "Plan", faults: "FaultProfile | None" = None, *, init: str | None = None,
            **limits: float) -> TrialSpec:
    """The `TrialSpec` of a runnable plan (its source text, not its path, travels)."""
    src = p.doc.sources.get(p.path) if p.doc is not None else None
    spec = TrialSpec(p.path, src.text if src is not None else None, p.hand_path,
                     p.scene.name if p.scene else None, faults, tuple(p.overrides),
                     tuple(sorted((k, float(v)) for k, v in limits.items())), init, tuple(sys.path),
                     tuple(sorted(p.options.items())))
    _PLANS.setdefault(spec.key, p)
    return spec


@record(kw_only=False)
class Job:
    """One trial to run: `key` names it to the caller (e.g. ``(point, seed)``)."""

    key: Hashable
    spec: TrialSpec
    seed: int
    record: bool = False


OnResult = Callable[[Job, "TrialResult"], None]


class Engine(Protocol):
    name: str
    workers: int

    def run(self, jobs: Sequence[Job], on_result: OnResult) -> None:
        """Run every job, calling `on_result` as each finishes (in any order). On
        KeyboardInterrupt the workers are stopped and it propagates."""

    def close(self) -> None: ...

    def __enter__(self) -> "Engine": ...

    def __exit__(self, *exc: Any) -> None: ...


def open_engine(name: str, workers: int = 1, **options: Any) -> Engine:
    """Start engine `name` with `workers` trial slots (options: the engine's, e.g.
    ``address`` for Ray, ``hard_limit``, ``trace``, ``view`` for local)."""
    module = ENGINES.get(name)
    if module is None:
        raise EngineError(f"unknown engine {name!r}; known: {', '.join(ENGINES)}")
    return import_module(module).open(workers, **options)


# ---------------------------------------------------------------------- in a worker
_PLANS: dict[str, "Plan"] = {}
_INITED: set[str] = set()


def plan_for(spec: TrialSpec) -> "Plan":
    """The plan of `spec`, built once per process; raises EngineError when it cannot run."""
    p = _PLANS.get(spec.key)
    if p is not None:
        return p
    from primdsl import api
    from primdsl.sim.run import plan

    if spec.init and spec.init not in _INITED:
        mod, _, fn = spec.init.partition(":")
        getattr(import_module(mod), fn)()
        _INITED.add(spec.init)
    doc = (api.loads(spec.task_text, spec.task_path, overrides=spec.overrides) if spec.task_text is not None
           else api.load(spec.task_path, overrides=spec.overrides))
    p = plan(doc, spec.hand, spec.scene, **{k: v for k, v in spec.plan_options if k in ("rig", "tip_sensors")})
    if p.problem is not None:
        raise EngineError(f"the worker cannot build the plan: {p.message}")
    if len(_PLANS) > 64:
        _PLANS.clear()
    _PLANS[spec.key] = p
    return p


def run_job(job: Job, trace: Any = None, view: bool = False, capture: Any = None) -> "TrialResult":
    """Run one job in this process (what every engine's worker does); `capture` (a
    `primdsl.sim.pictures.Capture`) takes its pictures."""
    from primdsl.sim.run import run_trial

    p = plan_for(job.spec)
    r = run_trial(p, job.seed, record=job.record, faults=job.spec.faults, trace=trace, view=view,
                  **({"capture": capture} if capture is not None else {}), **dict(job.spec.limits))
    if not job.record:
        r.series = None
    return r


def hard_limit(job: Job, override: float | None = None) -> float:
    """Seconds of wall time after which an engine kills the worker running `job`: the
    engine's `override`, else the trial's wall limit plus half of it (at least 10 s)."""
    if override is not None:
        return override
    from primdsl.sim.run import WALL_LIMIT

    wall = float(dict(job.spec.limits).get("wall_limit", WALL_LIMIT))
    return wall + max(10.0, 0.5 * wall)


def worker_setup(sys_path: Sequence[str] = ()) -> None:
    """One BLAS thread per worker, and the parent's import path."""
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    for entry in reversed(list(sys_path)):
        if entry not in sys.path:
            sys.path.insert(0, entry)


def lost(seed: int, failure: str, detail: str, wall: float) -> "TrialResult":
    """The result of a trial whose worker died or was killed."""
    from primdsl.sim.run import TrialResult

    return TrialResult(seed=seed, success=False, failure=failure, sim_s=0.0, wall_s=wall, detail=detail)
