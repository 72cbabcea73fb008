"""The ``local`` engine: trials in worker processes on this machine (in this process for
one worker, which is also the one that can open the viewer).

Each worker is a process of its own (``forkserver`` where the platform has it, else
``spawn``; never ``fork``) that ignores Ctrl-C (the parent stops it), builds a plan per
`TrialSpec` it is sent and runs one trial at a time. A worker whose trial runs
`hard_limit` seconds of wall time (default: the wall limit plus half of it, at least 10 s
more) is killed: its trial is a ``wall_limit`` failure; a worker that dies (a crash in C)
makes its trial a ``harness_error`` naming the exit code. Either way a new worker takes
its place; a worker that cannot build its plan raises `EngineError`.
"""
from __future__ import annotations

import multiprocessing as mp
import os
import shutil
import signal
import tempfile
import time
from collections import deque
from multiprocessing.connection import Connection, wait
from pathlib import Path
from typing import IO, Any, Sequence

from . import EngineError, Job, OnResult, lost, run_job, worker_setup

#: imported once by the fork server, so that a worker starts with them loaded
_PRELOAD = ["numpy", "mujoco", "primdsl.api", "primdsl.lower", "primdsl.analysis.matching",
            "primdsl.sim.engines", "primdsl.sim.run", "primdsl.runtime.interpreter", "primdsl.sim.backend",
            "primdsl.sim.faults", "primdsl.sim.scenes.cap_kit", "primdsl.sim.scenes.towel_kit"]
_STARTUP_LIMIT = 120.0  # s for a worker to start
_MAX_RESTARTS = 50


def _context() -> Any:
    if "forkserver" in mp.get_all_start_methods():
        ctx = mp.get_context("forkserver")
        try:
            ctx.set_forkserver_preload(_PRELOAD)
        except Exception:  # pragma: no cover - preload is an optimisation
            pass
        return ctx
    return mp.get_context("spawn")


def prestart() -> None:
    """Start the fork server now (it imports `_PRELOAD` in its own process), so that the
    workers of a coming run start sooner; harmless where there is none."""
    if _context().get_start_method() == "forkserver":
        from multiprocessing import forkserver

        try:
            forkserver.ensure_running()
        except Exception:  # pragma: no cover - an optimisation only
            pass


def _worker_main(conn: Connection, sys_path: tuple[str, ...], trace_dir: str | None) -> None:  # pragma: no cover
    """A worker: run jobs until told to stop (None)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    worker_setup(sys_path)
    conn.send(("ready", os.getpid()))
    while True:
        try:
            job = conn.recv()
        except EOFError:
            return
        if job is None:
            return
        trace = open(Path(trace_dir) / f"{job.seed}.jsonl", "w", encoding="utf-8") if trace_dir else None
        try:
            r = run_job(job, trace)
        except EngineError as exc:
            conn.send(("error", str(exc)))
            return
        except Exception as exc:
            conn.send(("error", f"the worker cannot start: {type(exc).__name__}: {exc}"))
            return
        finally:
            if trace is not None:
                trace.close()
        conn.send(("result", r))


class _Worker:
    """The parent's handle on one worker process."""

    def __init__(self, ctx: Any, sys_path: tuple[str, ...], trace_dir: str | None) -> None:
        self.conn, child = ctx.Pipe(duplex=True)
        self.proc = ctx.Process(target=_worker_main, args=(child, sys_path, trace_dir), daemon=True)
        self.proc.start()
        child.close()
        self.ready = False
        self.job: Job | None = None
        self.since = time.monotonic()

    def send(self, job: Job) -> None:
        self.job = job
        self.since = time.monotonic()
        self.conn.send(job)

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


class LocalEngine:
    """`workers` processes (or this one); see the module docstring."""

    name = "local"

    def __init__(self, workers: int = 1, *, hard_limit: float | None = None, trace: IO[str] | None = None,
                 view: bool = False, capture: Any = None) -> None:
        if (view or capture is not None) and workers > 1:
            raise EngineError("the viewer, stills and video need --jobs 1")
        self.capture = capture  # pictures of the first job run (in this process)
        self.workers = max(1, workers)
        self.hard_limit, self.trace, self.view = hard_limit, trace, view
        self._ctx: Any = None
        self._pool: list[_Worker] = []
        self._sys_path: tuple[str, ...] = ()
        self._tdir: str | None = None

    def __enter__(self) -> "LocalEngine":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close(kill=exc[0] is not None)

    # ------------------------------------------------------------------ running
    def run(self, jobs: Sequence[Job], on_result: OnResult) -> None:
        if not jobs:
            return
        if self.workers == 1 or len(jobs) == 1 and not self._pool:
            for job in jobs:
                capture, self.capture = self.capture, None
                on_result(job, run_job(job, self.trace, self.view, capture))
            return
        self._run_pool(list(jobs), on_result)

    def _start(self, sys_path: tuple[str, ...], n: int) -> None:
        if self._ctx is None:
            self._ctx = _context()
            self._sys_path = sys_path
            if self.trace is not None:
                self._tdir = tempfile.mkdtemp(prefix="primdsl-trace-")
        while len(self._pool) < n:
            self._pool.append(_Worker(self._ctx, self._sys_path, self._tdir))

    def _run_pool(self, jobs: list[Job], on_result: OnResult) -> None:
        from primdsl.sim.run import WALL_LIMIT

        self._start(jobs[0].spec.sys_path, min(self.workers, len(jobs)))
        todo: deque[Job] = deque(jobs)
        pool = self._pool
        restarts = 0
        left = len(jobs)

        def hard(job: Job) -> float:
            if self.hard_limit is not None:
                return self.hard_limit
            wall = float(dict(job.spec.limits).get("wall_limit", WALL_LIMIT))
            return wall + max(10.0, 0.5 * wall)

        def replace(w: _Worker) -> None:
            nonlocal restarts
            restarts += 1
            if restarts > _MAX_RESTARTS:
                raise EngineError(f"workers died {restarts} times; giving up")
            pool[pool.index(w)] = _Worker(self._ctx, self._sys_path, self._tdir)

        try:
            while left:
                for w in pool:
                    if w.ready and w.job is None and todo:
                        w.send(todo.popleft())
                for conn in wait([w.conn for w in pool], timeout=0.25):
                    w = next(x for x in pool if x.conn is conn)
                    try:
                        msg = conn.recv()
                    except (EOFError, OSError):
                        w.proc.join(2)
                        code = w.proc.exitcode
                        if w.job is None and not w.ready:
                            raise EngineError(f"a worker died while starting (exit code {code})")
                        if w.job is not None:
                            job, w.job = w.job, None
                            left -= 1
                            on_result(job, lost(job.seed, "harness_error",
                                                f"the worker process died (exit code {code})",
                                                time.monotonic() - w.since))
                        w.kill()
                        replace(w)
                        continue
                    if msg[0] == "error":
                        raise EngineError(msg[1])
                    if msg[0] == "ready":
                        w.ready = True
                        continue
                    job, w.job = w.job, None
                    left -= 1
                    on_result(job, msg[1])
                now = time.monotonic()
                for w in list(pool):
                    if w.job is not None and now - w.since > hard(w.job):
                        job, w.job = w.job, None
                        w.kill()
                        left -= 1
                        replace(w)
                        on_result(job, lost(job.seed, "wall_limit", f"the trial ran {now - w.since:.1f} s of wall "
                                            f"time; its worker was killed", now - w.since))
                    elif not w.ready and w.job is None and now - w.since > _STARTUP_LIMIT:
                        raise EngineError(f"a worker did not start within {_STARTUP_LIMIT:g} s")
        except BaseException:
            self.close(kill=True)
            raise
        finally:
            self._copy_traces(jobs)

    def _copy_traces(self, jobs: list[Job]) -> None:
        if self._tdir is None or self.trace is None:
            return
        for job in sorted(jobs, key=lambda j: j.seed):
            f = Path(self._tdir) / f"{job.seed}.jsonl"
            if f.exists():
                with f.open(encoding="utf-8") as fh:
                    shutil.copyfileobj(fh, self.trace)
                f.unlink()

    def close(self, kill: bool = False) -> None:
        for w in self._pool:
            w.kill() if kill else w.stop()
        self._pool = []
        if self._tdir is not None:
            shutil.rmtree(self._tdir, ignore_errors=True)
            self._tdir = None


def open(workers: int = 1, *, address: str | None = None, **options: Any) -> LocalEngine:  # noqa: A001
    if address:
        raise EngineError("--address is for --engine ray")
    return LocalEngine(workers, **options)
