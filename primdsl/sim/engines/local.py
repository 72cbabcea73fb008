"""The ``local`` engine: trials in worker processes on this machine (in this process for
one worker, which is also the one that can open the viewer).

Each worker is a process of its own (``forkserver`` where the platform has it, else
``spawn``; never ``fork``) that builds a plan per `TrialSpec` it is sent and runs one
trial at a time. A worker past `hard_limit` seconds of wall time is killed (a
``wall_limit`` failure) and one that dies makes its trial a ``harness_error``; a new
worker takes its place. docs/reliability.md, "Trial sweeps", says what each case gives.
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

from . import EngineError, Job, OnResult, hard_limit, lost, run_job, worker_setup

#: imported once by the fork server, so that a worker starts with them loaded
_PRELOAD = ["numpy", "mujoco", "primdsl.api", "primdsl.lower", "primdsl.analysis.matching",
            "primdsl.sim.engines", "primdsl.sim.run", "primdsl.runtime.interpreter", "primdsl.sim.backend",
            "primdsl.sim.faults", "primdsl.sim.scenes.cap_kit", "primdsl.sim.scenes.towel_kit"]
_STARTUP_LIMIT = 120.0  # s for a worker to start
#: jobs a worker holds at once (one running, the rest waiting in its pipe)
PIPELINE = 2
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
    """The parent's handle on one worker process and the jobs sent to it: the first is
    running (since `since`), the others wait in its pipe."""

    def __init__(self, ctx: Any, sys_path: tuple[str, ...], trace_dir: str | None) -> None:
        self.conn, child = ctx.Pipe(duplex=True)
        self.proc = ctx.Process(target=_worker_main, args=(child, sys_path, trace_dir), daemon=True)
        self.proc.start()
        child.close()
        self.ready = False
        self.jobs: deque[Job] = deque()
        self.since = time.monotonic()

    def send(self, job: Job) -> None:
        if not self.jobs:
            self.since = time.monotonic()
        self.jobs.append(job)
        self.conn.send(job)

    def finished(self) -> Job:
        """The running job is done; the next one sent (if any) starts now."""
        self.since = time.monotonic()
        return self.jobs.popleft()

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
        self.requeued = 0  # jobs that waited behind a trial whose worker died or was killed, run again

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
        self._start(jobs[0].spec.sys_path, min(self.workers, len(jobs)))
        todo: deque[Job] = deque(jobs)
        pool = self._pool
        restarts = 0
        left = len(jobs)

        def replace(w: _Worker) -> None:
            nonlocal restarts
            restarts += 1
            if restarts > _MAX_RESTARTS:
                raise EngineError(f"workers died {restarts} times; giving up")
            pool[pool.index(w)] = _Worker(self._ctx, self._sys_path, self._tdir)

        def lose(w: _Worker, failure: str, detail: str) -> None:
            """`w` is gone: its running job gets `failure`, the ones waiting behind it go
            back to the front of the queue."""
            nonlocal left
            job = w.jobs.popleft()
            todo.extendleft(reversed(w.jobs))
            self.requeued += len(w.jobs)
            w.jobs.clear()
            left -= 1
            on_result(job, lost(job.seed, failure, detail, time.monotonic() - w.since))

        try:
            while left:
                # each ready worker gets a job, and a second one waiting in its pipe while
                # there are more jobs than workers, so that it never waits for this
                # process between trials; near the end no job waits behind another
                for w in pool:
                    while w.ready and todo and (not w.jobs or len(w.jobs) < PIPELINE and len(todo) > len(pool)):
                        w.send(todo.popleft())
                for conn in wait([w.conn for w in pool], timeout=0.25):
                    w = next(x for x in pool if x.conn is conn)
                    try:
                        msg = conn.recv()
                    except (EOFError, OSError):
                        w.proc.join(2)
                        code = w.proc.exitcode
                        if not w.jobs and not w.ready:
                            raise EngineError(f"a worker died while starting (exit code {code})")
                        if w.jobs:
                            lose(w, "harness_error", f"the worker process died (exit code {code})")
                        w.kill()
                        replace(w)
                        continue
                    if msg[0] == "error":
                        raise EngineError(msg[1])
                    if msg[0] == "ready":
                        w.ready = True
                        continue
                    job = w.finished()
                    left -= 1
                    on_result(job, msg[1])
                now = time.monotonic()
                for w in list(pool):
                    if w.jobs and now - w.since > hard_limit(w.jobs[0], self.hard_limit):
                        w.kill()
                        replace(w)
                        lose(w, "wall_limit", f"the trial ran {now - w.since:.1f} s of wall time; its worker was killed")
                    elif not w.ready and not w.jobs and now - w.since > _STARTUP_LIMIT:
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
