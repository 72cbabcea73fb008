"""The ``ray`` engine: trials in Ray actors (extra ``[ray]``), one per trial slot.

Without an address it starts a local Ray with `workers` CPUs; with one (``HOST:PORT`` of
a cluster's head, ``ray://HOST:10001`` for Ray Client, or ``auto``) it joins that cluster
and uses `workers` actors of one CPU each. An actor builds a plan per `TrialSpec` (the
task's text travels with the job; the hand is a shipped profile's name or a path that
exists on every node) and runs one trial at a time, the next one waiting in its queue
while there are more jobs than actors. As on the local engine, a trial over its hard
limit has its actor killed (``wall_limit``), an actor that dies makes its trial a
``harness_error``, the job waiting behind it runs again, and a new actor takes its place.
"""
from __future__ import annotations

import socket
import time
from collections import deque
from typing import Any, Sequence

from . import EngineError, Job, MissingExtra, OnResult, hard_limit, lost

_MAX_RESTARTS = 50
_STARTUP_LIMIT = 120.0  # s for an actor to start
#: jobs an actor holds at once (one running, the rest waiting in its queue)
PIPELINE = 2


def _ray() -> Any:
    try:
        import ray
    except ImportError:
        raise MissingExtra("ray", "ray") from None
    return ray


class _TrialActor:
    """Runs jobs in a Ray worker process (its plans cached per spec)."""

    def __init__(self, sys_path: tuple[str, ...]) -> None:
        from primdsl.sim.engines import worker_setup

        worker_setup(sys_path)

    def ready(self) -> bool:
        import primdsl.sim.run  # noqa: F401 - warm up before the first trial

        return True

    def run(self, job: Job) -> Any:
        from primdsl.sim.engines import EngineError as _EngineError, run_job

        try:
            return ("result", run_job(job))
        except _EngineError as exc:
            return ("error", str(exc))


def check_address(address: str, timeout: float = 3.0) -> None:
    """A one-line EngineError when ``HOST:PORT`` (or ``ray://HOST:PORT``) does not answer;
    Ray itself would retry for a minute."""
    if address == "auto":
        import os
        import tempfile
        from pathlib import Path

        env = os.environ.get("RAY_ADDRESS")
        if env and env != "auto":
            return check_address(env, timeout)
        if not env and not (Path(tempfile.gettempdir()) / "ray" / "ray_current_cluster").exists():
            raise EngineError("--address auto: no Ray cluster runs on this node (start one with 'ray start --head')")
        return
    hostport = address.split("://", 1)[-1]
    host, _, port = hostport.rpartition(":")
    if not host or not port.isdigit():
        raise EngineError(f"--address {address!r}: give HOST:PORT of the cluster's head (or ray://HOST:PORT, auto)")
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=timeout):
            pass
    except OSError as exc:
        raise EngineError(f"cannot reach a Ray cluster at {address}: {exc.strerror or exc}") from None


class RayEngine:
    """See the module docstring."""

    name = "ray"

    def __init__(self, workers: int = 1, *, address: str | None = None, hard_limit: float | None = None,
                 trace: Any = None, view: bool = False, capture: Any = None) -> None:
        if trace is not None or view or capture is not None:
            raise EngineError("--trace, --view, --stills and --video need --engine local")
        ray = _ray()
        if address:
            check_address(address)
        self.workers = max(1, workers)
        self.hard_limit = hard_limit
        self._started = not ray.is_initialized()
        if self._started:
            try:
                if address:
                    ray.init(address=address, log_to_driver=False, logging_level="ERROR")
                else:
                    ray.init(num_cpus=self.workers, include_dashboard=False, log_to_driver=False,
                             logging_level="ERROR")
            except Exception as exc:
                raise EngineError(f"Ray did not start: {type(exc).__name__}: {exc}") from None
        self._ray = ray
        self._cls = ray.remote(num_cpus=1, max_restarts=0)(_TrialActor)
        self._pool: list[Any] = []
        self._starting: dict[Any, tuple[Any, float]] = {}  # ready ref -> (actor, since)
        self._ready: set[Any] = set()
        self.requeued = 0  # jobs that waited behind a trial whose actor died or was killed, run again

    def __enter__(self) -> "RayEngine":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def _actor(self, sys_path: tuple[str, ...]) -> Any:
        """A new actor; it takes jobs once its `ready` answers (a trial's hard limit
        counts from then, not while the cluster finds it a CPU)."""
        actor = self._cls.remote(sys_path)
        self._starting[actor.ready.remote()] = (actor, time.monotonic())
        return actor

    def run(self, jobs: Sequence[Job], on_result: OnResult) -> None:
        if not jobs:
            return
        ray = self._ray
        sys_path = jobs[0].spec.sys_path
        while len(self._pool) < min(self.workers, len(jobs)):
            self._pool.append(self._actor(sys_path))
        todo = list(reversed(jobs))  # popped from the end
        # actor -> its (ref, job)s, the first one running
        queued: dict[Any, deque[tuple[Any, Job]]] = {a: deque() for a in self._pool}
        since: dict[Any, float] = {}  # actor -> when its running job started
        restarts = 0

        def replace(actor: Any) -> None:
            nonlocal restarts
            restarts += 1
            if restarts > _MAX_RESTARTS:
                raise EngineError(f"Ray actors died {restarts} times; giving up")
            self._ready.discard(actor)
            new = self._actor(sys_path)
            self._pool[self._pool.index(actor)] = new
            queued[new] = deque()

        def lose(actor: Any, failure: str, detail: str) -> None:
            """`actor` is gone: its running job gets `failure`, the ones waiting behind it
            go back to the queue."""
            line = queued.pop(actor)
            _ref, job = line.popleft()
            todo.extend(waiting for _r, waiting in reversed(line))
            self.requeued += len(line)
            on_result(job, lost(job.seed, failure, detail, time.monotonic() - since.pop(actor, time.monotonic())))

        try:
            while todo or any(queued.values()):
                # each ready actor gets a job, and a second one waiting in its queue while
                # there are more jobs than actors (no wait for this process between trials)
                for actor in self._pool:
                    line = queued[actor]
                    while actor in self._ready and todo and (not line or len(line) < PIPELINE and len(todo) > len(self._pool)):
                        job = todo.pop()
                        if not line:
                            since[actor] = time.monotonic()
                        line.append((actor.run.remote(job), job))
                # the running jobs only: one waiting behind a dead actor fails first at times
                heads = [line[0][0] for line in queued.values() if line]
                done, _ = ray.wait([*heads, *self._starting], num_returns=1, timeout=0.25)
                for ref in done:
                    if ref in self._starting:
                        actor, _since = self._starting.pop(ref)
                        try:
                            ray.get(ref)
                        except ray.exceptions.RayError as exc:
                            raise EngineError(f"a Ray actor did not start: {type(exc).__name__}: {exc}") from None
                        self._ready.add(actor)
                        continue
                    actor = next(a for a, line in queued.items() if line and line[0][0] is ref)
                    try:
                        msg = ray.get(ref)
                    except ray.exceptions.RayActorError as exc:
                        lose(actor, "harness_error", f"the Ray actor died: {type(exc).__name__}")
                        replace(actor)
                        continue
                    except ray.exceptions.RayError as exc:
                        raise EngineError(f"Ray: {type(exc).__name__}: {exc}") from None
                    if msg[0] == "error":
                        raise EngineError(msg[1])
                    _ref, job = queued[actor].popleft()
                    since[actor] = time.monotonic()
                    on_result(job, msg[1])
                now = time.monotonic()
                for actor, line in list(queued.items()):
                    if line and now - since[actor] > hard_limit(line[0][1], self.hard_limit):
                        elapsed = now - since[actor]
                        ray.kill(actor, no_restart=True)
                        lose(actor, "wall_limit", f"the trial ran {elapsed:.1f} s of wall time; its actor was killed")
                        replace(actor)
                for ref, (actor, started) in list(self._starting.items()):
                    if now - started > _STARTUP_LIMIT:
                        raise EngineError(f"no Ray actor started within {_STARTUP_LIMIT:g} s (does the cluster have "
                                          f"{self.workers} CPUs free?)")
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        ray = self._ray
        for actor in self._pool:
            try:
                ray.kill(actor, no_restart=True)
            except Exception:  # pragma: no cover - already gone
                pass
        self._pool = []
        self._starting.clear()
        self._ready.clear()
        if self._started and ray.is_initialized():
            ray.shutdown()
            self._started = False


def open(workers: int = 1, **options: Any) -> RayEngine:  # noqa: A001
    return RayEngine(workers, **options)
