"""Trials in worker processes (``primdsl run --jobs K``) and the files of ``--out DIR``.

`run_parallel(plan, seed, trials, jobs)` is what `primdsl.sim.run.run_trials` calls for
``jobs > 1``. Each worker is a process of its own (``forkserver`` where the platform has
it, else ``spawn``; never ``fork``) that builds its own plan from the task's path and
source text (a `WorkerSpec`: strings, the fault profile, the limits; no `Document` is
pickled), then runs the trials it is sent one at a time and sends back `TrialResult`s.
Trial i always has seed ``seed + i`` and a trial is a pure function of the plan and its
seed, so the results are the same for any number of jobs; they are returned in seed
order, `on_trial` is called as they finish.

Nothing ends the sweep but the end of its trials:

* every program state has a timeout (the interpreter's) and every trial a wall limit
  (the interpreter's ``wall_limit``, checked every 256 ticks); beyond that, a worker
  whose trial runs `hard_limit` seconds of wall time (default: the wall limit plus half
  of it, at least 10 s more) is killed; its trial is a ``wall_limit`` failure and a new
  worker takes its place;
* a numerical blow-up is the trial's ``simulation_unstable`` (the backend raises
  `BackendFault`, the interpreter ends the run); any other exception in a trial is its
  ``harness_error``; a worker that dies (a crash in C) makes its trial a
  ``harness_error`` naming the exit code, and is replaced.

A worker that cannot build its plan (it would fail the same way in the parent, which
built the plan first) raises `SweepError`.

`write_out(dir, summary, text)` writes the per-trial results (``trials.jsonl``: one JSON
line per trial, seed order), ``summary.json`` (the JSON of ``primdsl run``, without the
results), ``summary.txt`` (the text summary and table) and the plots: ``<scene>.png``
(the scene kit's figure of the recorded first trial) and ``sweep.png`` (outcome per
seed, failures by class, wall and simulated time per trial), when matplotlib is there.
"""
from __future__ import annotations

import json
import multiprocessing as mp
import os
import shutil
import sys
import tempfile
import time
from collections import deque
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any, Callable

if TYPE_CHECKING:  # pragma: no cover
    from primdsl.sim.faults import FaultProfile
    from primdsl.sim.run import Plan, Summary, TrialResult

#: imported once by the fork server, so that a worker starts with them loaded
_PRELOAD = ["numpy", "mujoco", "primdsl.api", "primdsl.lower", "primdsl.analysis.matching",
            "primdsl.sim.sweep", "primdsl.sim.run", "primdsl.runtime.interpreter", "primdsl.sim.backend",
            "primdsl.sim.faults", "primdsl.sim.scenes.cap_kit", "primdsl.sim.scenes.towel_kit"]
_STARTUP_LIMIT = 120.0  # s for a worker to build its plan
_MAX_RESTARTS = 50


class SweepError(RuntimeError):
    """The sweep cannot run (a worker cannot build its plan, or workers keep dying)."""


@dataclass(frozen=True)
class WorkerSpec:
    """Everything a worker needs to build its own plan and run trials (picklable)."""

    task_path: str
    task_text: str | None  # the source the parent's plan was built from (None: read the path)
    hand: str
    scene: str | None
    faults: "FaultProfile | None" = None
    limits: dict[str, float] = field(default_factory=dict)  # wall_limit, max_time, control_period
    trace_dir: str | None = None  # write trial seed's trace to trace_dir/<seed>.jsonl
    init: str | None = None  # "module:function" called first in every worker (tests, instrumentation)
    sys_path: tuple[str, ...] = ()
    plan_options: dict[str, Any] = field(default_factory=dict)  # `Plan.options` (rig, tip_sensors)


def _context() -> Any:
    methods = mp.get_all_start_methods()
    if "forkserver" in methods:
        ctx = mp.get_context("forkserver")
        try:
            ctx.set_forkserver_preload(_PRELOAD)
        except Exception:  # pragma: no cover - preload is an optimisation
            pass
        return ctx
    return mp.get_context("spawn")


def prestart() -> None:
    """Start the fork server now (it imports `_PRELOAD` in its own process), so that the
    workers of a coming `run_parallel` start sooner; harmless where there is none."""
    ctx = _context()
    if ctx.get_start_method() == "forkserver":
        from multiprocessing import forkserver

        try:
            forkserver.ensure_running()
        except Exception:  # pragma: no cover - an optimisation only
            pass


def _worker_main(conn: Connection, spec: WorkerSpec) -> None:  # pragma: no cover - runs in a worker
    """A worker: build the plan, then run trials until told to stop (None)."""
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    for entry in reversed(spec.sys_path):
        if entry not in sys.path:
            sys.path.insert(0, entry)
    try:
        if spec.init:
            import importlib

            mod, _, fn = spec.init.partition(":")
            getattr(importlib.import_module(mod), fn)()
        from primdsl import api
        from primdsl.sim.run import plan, run_trial

        doc = api.loads(spec.task_text, spec.task_path) if spec.task_text is not None else api.load(spec.task_path)
        p = plan(doc, spec.hand, spec.scene, **{k: v for k, v in spec.plan_options.items() if k in ("rig", "tip_sensors")})
        if p.problem is not None:
            conn.send(("error", f"the worker cannot build the plan: {p.message}"))
            return
    except Exception as exc:
        conn.send(("error", f"the worker cannot start: {type(exc).__name__}: {exc}"))
        return
    conn.send(("ready", os.getpid()))
    while True:
        try:
            msg = conn.recv()
        except EOFError:
            return
        if msg is None:
            return
        i, seed, record = msg
        trace = open(Path(spec.trace_dir) / f"{seed}.jsonl", "w", encoding="utf-8") if spec.trace_dir else None
        try:
            r = run_trial(p, seed, record=record, faults=spec.faults, trace=trace, **spec.limits)
        finally:
            if trace is not None:
                trace.close()
        r.series = r.series if record else None
        conn.send(("result", i, r))


class _Worker:
    """The parent's handle on one worker process."""

    def __init__(self, ctx: Any, spec: WorkerSpec) -> None:
        self.conn, child = ctx.Pipe(duplex=True)
        self.proc = ctx.Process(target=_worker_main, args=(child, spec), daemon=True)
        self.proc.start()
        child.close()
        self.ready = False
        self.job: tuple[int, int] | None = None  # (trial index, seed)
        self.since = time.monotonic()

    def send(self, i: int, seed: int, record: bool) -> None:
        self.job = (i, seed)
        self.since = time.monotonic()
        self.conn.send((i, seed, record))

    def kill(self) -> None:
        if self.proc.is_alive():
            self.proc.kill()
        self.proc.join(5)
        self.conn.close()

    def stop(self) -> None:
        try:
            self.conn.send(None)
        except (OSError, BrokenPipeError):
            pass
        self.proc.join(2)
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join(2)
        self.conn.close()


def _lost(seed: int, failure: str, detail: str, wall: float) -> "TrialResult":
    from primdsl.sim.run import TrialResult

    return TrialResult(seed=seed, success=False, failure=failure, sim_s=0.0, wall_s=wall, detail=detail)


def run_parallel(p: "Plan", seed: int, trials: int, jobs: int, *,
                 on_trial: Callable[[int, "TrialResult"], None] | None = None, record: str = "none",
                 faults: "FaultProfile | None" = None, trace: IO[str] | None = None,
                 hard_limit: float | None = None, init: str | None = None, view: bool = False,
                 **limits: float) -> list["TrialResult"]:
    """Trials ``seed .. seed + trials - 1`` of `p` in `jobs` worker processes; see the
    module docstring. `limits`: ``wall_limit``, ``max_time``, ``control_period`` of
    `run_trial`. `trace` receives every trial's trace in seed order at the end."""
    from primdsl.sim.run import WALL_LIMIT

    if view:
        raise SweepError("the viewer needs --jobs 1")
    src = p.doc.sources.get(p.path) if p.doc is not None else None
    wall_limit = float(limits.get("wall_limit", WALL_LIMIT))
    hard = hard_limit if hard_limit is not None else wall_limit + max(10.0, 0.5 * wall_limit)
    tdir = tempfile.mkdtemp(prefix="primdsl-trace-") if trace is not None else None
    spec = WorkerSpec(p.path, src.text if src is not None else None, p.hand_path,
                      p.scene.name if p.scene else None, faults, dict(limits), tdir, init, tuple(sys.path),
                      dict(p.options))
    ctx = _context()
    todo: deque[int] = deque(range(trials))
    results: list[TrialResult | None] = [None] * trials
    workers = [_Worker(ctx, spec) for _ in range(min(jobs, trials))]
    restarts = 0

    def finish(i: int, r: "TrialResult") -> None:
        results[i] = r
        if on_trial is not None:
            on_trial(i, r)

    def replace(w: _Worker) -> None:
        nonlocal restarts
        restarts += 1
        if restarts > _MAX_RESTARTS:
            raise SweepError(f"workers died {restarts} times; giving up")
        workers[workers.index(w)] = _Worker(ctx, spec)

    try:
        done = 0
        while done < trials:
            for w in workers:
                if w.ready and w.job is None and todo:
                    i = todo.popleft()
                    w.send(i, seed + i, record == "all" or (record == "first" and i == 0))
            ready = wait([w.conn for w in workers], timeout=0.25)
            for conn in ready:
                w = next(x for x in workers if x.conn is conn)
                try:
                    msg = conn.recv()
                except (EOFError, OSError):
                    w.proc.join(2)
                    code = w.proc.exitcode
                    if w.job is None and not w.ready:
                        raise SweepError(f"a worker died while starting (exit code {code})")
                    if w.job is not None:
                        i, s = w.job
                        finish(i, _lost(s, "harness_error", f"the worker process died (exit code {code})",
                                        time.monotonic() - w.since))
                        done += 1
                    w.kill()
                    replace(w)
                    continue
                if msg[0] == "error":
                    raise SweepError(msg[1])
                if msg[0] == "ready":
                    w.ready = True
                    continue
                _, i, r = msg
                w.job = None
                finish(i, r)
                done += 1
            now = time.monotonic()
            for w in list(workers):
                if w.job is not None and now - w.since > hard:
                    i, s = w.job
                    w.kill()
                    finish(i, _lost(s, "wall_limit", f"the trial ran {now - w.since:.1f} s of wall time; "
                                    f"its worker was killed", now - w.since))
                    done += 1
                    replace(w)
                elif not w.ready and w.job is None and now - w.since > _STARTUP_LIMIT:
                    raise SweepError(f"a worker did not start within {_STARTUP_LIMIT:g} s")
    finally:
        for w in workers:
            w.stop()
        if tdir is not None:
            if trace is not None:
                for i in range(trials):
                    f = Path(tdir) / f"{seed + i}.jsonl"
                    if f.exists():
                        with f.open(encoding="utf-8") as fh:
                            shutil.copyfileobj(fh, trace)
            shutil.rmtree(tdir, ignore_errors=True)
    return [r for r in results if r is not None]


# ---------------------------------------------------------------------- --out DIR
def write_out(out: str | Path, summary: "Summary", text: str) -> list[Path]:
    """Write the sweep's files into `out` (created); returns the paths written."""
    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)
    written = []
    path = d / "trials.jsonl"
    with path.open("w", encoding="utf-8") as fh:
        for r in summary.results:
            fh.write(json.dumps(r.to_dict()) + "\n")
    written.append(path)
    path = d / "summary.json"
    path.write_text(json.dumps(summary.to_dict(trials=False), indent=2) + "\n", encoding="utf-8")
    written.append(path)
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        text += "\n(no plots: matplotlib is not installed)"
    else:
        from primdsl.sim.plot import save_plot

        written.append(save_plot(d / f"{summary.scene}.png", summary))
        written.append(save_sweep_plot(d / "sweep.png", summary))
    path = d / "summary.txt"
    path.write_text(text + "\n", encoding="utf-8")
    written.append(path)
    return written


def save_sweep_plot(path: str | Path, summary: "Summary") -> Path:
    """Outcome per seed, failures by class, wall and simulated seconds per trial."""
    from primdsl.sim.plot import _pyplot

    plt = _pyplot()
    fig = plt.figure(figsize=(9.0, 6.0), layout="constrained")
    (a1, a2), (a3, a4) = fig.subplots(2, 2)
    rs = summary.results
    seeds = [r.seed for r in rs]
    a1.scatter(seeds, [r.sim_s for r in rs], c=["tab:green" if r.success else "tab:red" for r in rs], s=10)
    a1.set_xlabel("seed")
    a1.set_ylabel("simulated s")
    a1.set_title("trials (green: success, red: failure)", fontsize=9)
    fails = summary.failures
    if fails:
        a2.barh(list(fails), list(fails.values()), color="tab:red")
        a2.invert_yaxis()
    else:
        a2.text(0.5, 0.5, "no failures", ha="center", va="center")
    a2.set_title("failures by class", fontsize=9)
    a3.hist([r.wall_s for r in rs], bins=20, color="0.4")
    a3.set_xlabel("wall s per trial")
    a4.hist([r.sim_s for r in rs], bins=20, color="0.4")
    a4.set_xlabel("simulated s per trial")
    fig.suptitle(f"{summary.task} on {summary.hand}, faults {summary.faults or 'none'}: "
                 f"{summary.successes}/{summary.trials} succeeded", fontsize=11)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
