"""Many trials: `run_trials` (one plan's seeds on an engine), `sweep` (a grid of parameter
values, each point over the same seeds), and the files of ``--out DIR``.

With `out`, every finished trial is appended to ``DIR/trials.jsonl`` at once (flushed),
beside ``DIR/run.json``, what the run is (task text, hand, scene, faults, ``--set``,
limits; for a sweep its grid too). `resume=True` reads the journal back and runs only
the seeds it lacks; an `out` holding another run is refused (`OutError`). Ctrl-C stops
the engine and raises `Interrupted` carrying the summary of what finished.
`write_out` / `write_sweep_out` write the final files (docs/reliability.md, docs/scale.md).
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import re
import time
from dataclasses import field
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any, Callable, Iterable, Sequence

from primdsl.records import record
from primdsl.sim.engines import EngineError, Job, open_engine, spec_of
from primdsl.sim.run import Plan, Summary, TrialResult, plan, wilson

if TYPE_CHECKING:  # pragma: no cover
    from primdsl.sim.faults import FaultProfile

SweepError = EngineError  # the name callers of `run_trials` know
JOURNAL = "trials.jsonl"
MANIFEST = "run.json"


class OutError(ValueError):
    """``--out DIR`` cannot be used: it holds another run, or this one without --resume."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C during trials: `summary` holds what finished (a `Summary` or `SweepResult`)."""

    def __init__(self, summary: Any) -> None:
        super().__init__()
        self.summary = summary


# ---------------------------------------------------------------------- the journal
def _sha(text: str | bytes | None) -> str | None:
    if text is None:
        return None
    return hashlib.sha256(text.encode("utf-8") if isinstance(text, str) else text).hexdigest()[:16]


def identity(p: Plan, faults: "FaultProfile | None", limits: dict[str, float], **extra: Any) -> dict[str, Any]:
    """What a run is, as ``run.json`` records it: the outcomes of its seeds follow from it."""
    src = p.doc.sources.get(p.path) if p.doc is not None else None
    hand = Path(p.hand_path)
    return {
        "task": p.task, "task_path": p.path, "task_sha": _sha(src.text if src is not None else None),
        "hand": p.hand, "hand_sha": _sha(hand.read_bytes()) if hand.is_file() else None,
        "scene": p.scene.name if p.scene else None,
        "faults": faults.name if faults is not None else "none", "faults_sha": _sha(repr(faults)),
        "set": list(p.overrides), "limits": {k: float(v) for k, v in sorted(limits.items())},
        "options": {k: v for k, v in sorted(p.options.items())}, **extra,
    }


_WHAT = {"task_sha": "the task file's text", "hand_sha": "the hand profile", "task": "the task", "hand": "the hand",
         "scene": "the scene", "faults": "the fault profile", "faults_sha": "the fault profile",
         "set": "the --set values", "limits": "the limits", "options": "--rig or --tip-sensors", "kind": "the command", "grid": "the --param grid"}


class Journal:
    """``DIR/trials.jsonl`` of one run: the rows found (resume) and each new one appended."""

    def __init__(self, out: str | Path, ident: dict[str, Any], resume: bool) -> None:
        self.dir = Path(out)
        if self.dir.exists() and not self.dir.is_dir():
            raise OutError(f"--out {out}: not a directory")
        self.dir.mkdir(parents=True, exist_ok=True)
        man, path = self.dir / MANIFEST, self.dir / JOURNAL
        self.rows: list[dict[str, Any]] = []
        if man.exists():
            try:
                old = json.loads(man.read_text(encoding="utf-8"))
            except (OSError, ValueError) as exc:
                raise OutError(f"--out {out}: {MANIFEST} is unreadable ({exc}); give another --out") from None
            diff = [k for k in sorted(set(old) | set(ident)) if k not in ("task_path",) and old.get(k) != ident.get(k)]
            if diff:
                what = ", ".join(dict.fromkeys(_WHAT.get(k, k) for k in diff))
                raise OutError(f"--out {out} holds a run of {old.get('task')} on {old.get('hand')} with faults "
                               f"{old.get('faults')}; this one differs in {what}: refused (give another --out)")
            self.rows = _read_rows(path)
            if self.rows and not resume:
                raise OutError(f"--out {out} holds {len(self.rows)} finished trials of this run: give --resume to "
                               "continue it, or another --out")
        elif path.exists() and path.stat().st_size:
            raise OutError(f"--out {out} holds trials of an unknown run (no {MANIFEST}): give another --out")
        tmp = man.with_name(f".{MANIFEST}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps(ident, indent=2) + "\n", encoding="utf-8")
        os.replace(tmp, man)
        self._fh: IO[str] | None = path.open("a", encoding="utf-8")

    def add(self, r: TrialResult, **key: Any) -> None:
        if self._fh is not None:
            self._fh.write(json.dumps({**key, **r.to_dict()}) + "\n")
            self._fh.flush()

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None


def _read_rows(path: Path) -> list[dict[str, Any]]:
    """The journal's complete lines; a line cut by a kill is dropped (and cut off the file)."""
    if not path.exists():
        return []
    data = path.read_bytes()
    end = data.rfind(b"\n") + 1
    if end < len(data):
        with path.open("r+b") as fh:
            fh.truncate(end)
    rows = []
    for line in data[:end].decode("utf-8", "replace").splitlines():
        try:
            rows.append(json.loads(line))
        except ValueError:
            continue
    return rows


def _result(row: dict[str, Any]) -> TrialResult:
    return TrialResult.from_dict(row)


# ---------------------------------------------------------------------- one plan's trials
def run_trials(p: Plan, seed: int = 0, trials: int = 1, *, on_trial: Callable[[int, TrialResult], None] | None = None,
               record: str = "none", jobs: int = 1, faults: "FaultProfile | None" = None, engine: str = "local",
               address: str | None = None, out: str | Path | None = None, resume: bool = False,
               hard_limit: float | None = None, init: str | None = None, trace: IO[str] | None = None,
               view: bool = False, capture: Any = None, **limits: float) -> Summary:
    """Trials ``seed .. seed + trials - 1`` of a runnable plan on `engine` with `jobs`
    workers: the same results trial for trial whatever the engine and the number of
    workers, in seed order. `record`: 'none', 'first' (the per tick series of the first
    trial run, for plots) or 'all'. `on_trial(i, result)` as trials finish (any order).
    `out`/`resume`: the journal (module docstring). `capture` (a
    `primdsl.sim.render.Capture`) takes pictures of the first trial run, in this process.
    `limits`: ``wall_limit``, ``max_time``, ``control_period`` of `run_trial`."""
    if p.problem is not None or p.scene is None or p.program is None:
        raise ValueError(f"the plan cannot run: {p.message}")
    journal = Journal(out, identity(p, faults, limits, kind="run"), resume) if out is not None else None
    done: dict[int, TrialResult] = {}
    if journal is not None:
        for row in journal.rows:
            s = int(row["seed"])
            if seed <= s < seed + trials:
                done.setdefault(s, _result(row))
    spec = spec_of(p, faults, init=init, **limits)
    todo = [s for s in range(seed, seed + trials) if s not in done]
    jobs_ = [Job(s, spec, s, record == "all" or (record == "first" and k == 0)) for k, s in enumerate(todo)]
    results = dict(done)
    workers = max(1, min(jobs, len(todo))) if jobs > 1 and capture is None else 1

    def finish(job: Job, r: TrialResult) -> None:
        results[job.seed] = r
        if journal is not None:
            journal.add(r)
        if on_trial is not None:
            on_trial(job.seed - seed, r)

    t0 = time.perf_counter()
    interrupted = False
    try:
        if jobs_:
            options = {"capture": capture} if capture is not None else {}
            with open_engine(engine, workers, address=address, hard_limit=hard_limit, trace=trace, view=view,
                             **options) as eng:
                eng.run(jobs_, finish)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if journal is not None:
            journal.close()
    summary = Summary(p.task, p.hand, p.scene.name, seed, [results[s] for s in sorted(results)],
                      dict(p.program.params), p.program, faults=faults.name if faults is not None else None,
                      jobs=workers, elapsed=time.perf_counter() - t0, engine=engine, overrides=tuple(p.overrides),
                      resumed=len(done), interrupted=interrupted, planned=trials,
                      frames=capture.record() if capture is not None else {}, simulated_hand=dict(p.simulated))
    if interrupted:
        raise Interrupted(summary)
    return summary


# ---------------------------------------------------------------------- --out DIR of run
def write_out(out: str | Path, summary: Summary, text: str) -> list[Path]:
    """Write the files of ``run --out DIR`` (created): ``trials.jsonl`` (rewritten in seed
    order, keeping journalled seeds outside the summary), ``summary.json`` (the JSON of ``primdsl run``, without the results),
    ``summary.txt`` and, with matplotlib, ``<scene>.png`` (the kit's figure of the
    recorded trial) and ``sweep.png`` (outcome per seed, failures by class, times)."""
    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)
    rows = {r.seed: r.to_dict() for r in summary.results}
    for row in _read_rows(d / JOURNAL):  # journalled seeds outside this summary's range stay
        rows.setdefault(int(row["seed"]), row)
    written = [_write_lines(d / JOURNAL, (json.dumps(rows[s]) for s in sorted(rows)))]
    written.append(_write_text(d / "summary.json", json.dumps(summary.to_dict(trials=False), indent=2) + "\n"))
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        text += "\n(no plots: matplotlib is not installed)"
    else:
        from primdsl.sim.plot import save_plot

        if summary.results:
            written.append(save_plot(d / f"{summary.scene}.png", summary))
            written.append(save_sweep_plot(d / "sweep.png", summary))
    written.append(_write_text(d / "summary.txt", text + "\n"))
    return written


def _write_text(path: Path, text: str) -> Path:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)
    return path


def _write_lines(path: Path, lines: Iterable[str]) -> Path:
    return _write_text(path, "".join(line + "\n" for line in lines))


def save_sweep_plot(path: str | Path, summary: Summary) -> Path:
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


# ---------------------------------------------------------------------- parameter grids
class SweepInputError(ValueError):
    """A --param that cannot be swept (one line, for the CLI)."""


_NUM = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")
_RANGE = re.compile(r"^\s*([A-Za-z_][A-Za-z_0-9]*)\s*=\s*(.+?)\s*\.\.\s*(.+?)\s*(?::\s*(\S+))?\s*$")


@record(kw_only=False)
class ParamRange:
    """``NAME=LOW..HIGH[:N]``: `low` and `high` in `unit` (the unit written)."""

    name: str
    low: float
    high: float
    unit: str
    n: int = 0  # 0: a range to search (tune), not a grid
    text: str = ""

    def values(self) -> list[float]:
        if self.n <= 1:
            return [self.low]
        step = (self.high - self.low) / (self.n - 1)
        return [_tidy(self.low + i * step) for i in range(self.n)]

    def setting(self, value: float) -> str:
        """The ``--set`` argument of a value."""
        return f"{self.name}={fmt_value(value)}" + (f" {self.unit}" if self.unit else "")

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "low": self.low, "high": self.high, "unit": self.unit,
                **({"n": self.n} if self.n else {})}


def _tidy(v: float) -> float:
    return float(f"{v:.12g}")


def fmt_value(v: float) -> str:
    return f"{v:.10g}"


def parse_range(text: str, *, grid: bool = True) -> ParamRange:
    """``NAME=LOW..HIGH:N`` (grid) or ``NAME=LOW..HIGH`` (tune); a unit after HIGH alone is
    LOW's too. One-line `SweepInputError`s; the values' kind is checked against the task
    by `check_ranges`."""
    from primdsl import units as U

    m = _RANGE.match(text)
    form = "NAME=LOW..HIGH:N" if grid else "NAME=LOW..HIGH"
    if not m:
        raise SweepInputError(f"--param {text!r}: expected {form}, e.g. 'f_grasp=4 N..10 N" + (":4'" if grid else "'"))
    name, lo_t, hi_t, n_t = m.groups()
    if grid and n_t is None:
        raise SweepInputError(f"--param {text!r}: give the number of values, {form}")
    if not grid and n_t is not None:
        raise SweepInputError(f"--param {text!r}: tune searches the range; give {form} without :N")
    lo_m, hi_m = _NUM.match(lo_t), _NUM.match(hi_t)
    if not lo_m or not hi_m:
        raise SweepInputError(f"--param {text!r}: LOW and HIGH are numbers with a unit, e.g. 4 N..10 N")
    lo, lo_u = float(lo_m.group(1)), lo_m.group(2)
    hi, hi_u = float(hi_m.group(1)), hi_m.group(2)
    unit = hi_u or lo_u
    if lo_u and hi_u and lo_u != hi_u:
        try:
            a, b = U.parse_unit(lo_u), U.parse_unit(hi_u)
        except U.UnitError as exc:
            raise SweepInputError(f"--param {text!r}: {exc}") from None
        if a.dim != b.dim:
            raise SweepInputError(f"--param {text!r}: LOW is {U.describe(a.dim)}, HIGH {U.describe(b.dim)}")
        hi, unit = _tidy(hi * b.scale / a.scale), lo_u
    if unit:
        try:
            U.parse_unit(unit)
        except U.UnitError as exc:
            raise SweepInputError(f"--param {text!r}: {exc}") from None
    if not math.isfinite(lo) or not math.isfinite(hi):
        raise SweepInputError(f"--param {text!r}: LOW and HIGH must be finite")
    if lo > hi:
        raise SweepInputError(f"--param {text!r}: LOW is above HIGH")
    n = 0
    if n_t is not None:
        if not re.fullmatch(r"[-+]?\d+", n_t):
            raise SweepInputError(f"--param {text!r}: N must be a whole number, not {n_t!r}")
        n = int(n_t)
        if n < 1:
            raise SweepInputError(f"--param {text!r}: N must be at least 1")
    elif not grid and lo == hi:
        raise SweepInputError(f"--param {text!r}: an empty range (LOW equals HIGH)")
    return ParamRange(name, lo, hi, unit, n, text)


def check_ranges(task: str | Path, ranges: Sequence[ParamRange], overrides: Sequence[str] = ()) -> None:
    """Each range's name is a scalar parameter of the task and its unit of the file's
    kind (through the ``--set`` check); a repeated name is an error. `SweepInputError`."""
    from primdsl import api

    seen: set[str] = set()
    for r in ranges:
        if r.name in seen:
            raise SweepInputError(f"--param {r.text!r}: {r.name} is given twice")
        seen.add(r.name)
        for value in {r.low, r.high}:
            doc = api.load(task, overrides=[*overrides, r.setting(value)])
            own = [d for d in doc.errors if d.span is not None and d.span.file.startswith("<--set ")]
            if own:
                raise SweepInputError(f"--param {r.text!r}: {own[0].message}")
            if not doc.ok:
                return  # the file's own errors: the plan reports them


@record(frozen=False, kw_only=False)
class Point:
    """One grid point: its values (in the ranges' units) and its trials."""

    values: dict[str, float]
    settings: tuple[str, ...]
    results: list[TrialResult] = field(default_factory=list)

    @property
    def trials(self) -> int:
        return len(self.results)

    @property
    def successes(self) -> int:
        return sum(r.success for r in self.results)

    def to_dict(self) -> dict[str, Any]:
        from collections import Counter

        n, k = self.trials, self.successes
        lo, hi = wilson(k, n)
        fails = Counter(r.failure for r in self.results if not r.success)
        return {"values": dict(self.values), "set": " ".join(f"--set '{s}'" for s in self.settings),
                "trials": n, "successes": k, "success_rate": round(k / n, 6) if n else 0.0,
                "ci95": [round(lo, 6), round(hi, 6)],
                "failures": dict(sorted(fails.items(), key=lambda kv: (-kv[1], kv[0] or "")))}


@record(frozen=False, kw_only=False)
class SweepResult:
    task: str
    hand: str
    scene: str
    seed: int
    trials: int  # per point
    ranges: list[ParamRange]
    points: list[Point]
    faults: str | None = None
    engine: str = "local"
    jobs: int = 1
    elapsed: float = 0.0
    resumed: int = 0
    interrupted: bool = False
    overrides: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        ran = sum(p.trials for p in self.points) - self.resumed
        return {"task": self.task, "hand": self.hand, "scene": self.scene, "faults": self.faults or "none",
                "seeds": [self.seed, self.seed + self.trials - 1], "trials_per_point": self.trials,
                "params": [r.to_dict() for r in self.ranges], "set": list(self.overrides),
                "points": [p.to_dict() for p in self.points], "engine": self.engine, "jobs": self.jobs,
                "elapsed_s": round(self.elapsed, 3), "trials_per_s": round(ran / self.elapsed, 4) if self.elapsed > 0 else None,
                "resumed": self.resumed, "interrupted": self.interrupted}


def grid(ranges: Sequence[ParamRange]) -> list[dict[str, float]]:
    """The product of the ranges' values, the last range varying fastest."""
    return [dict(zip([r.name for r in ranges], combo)) for combo in itertools.product(*(r.values() for r in ranges))]


def plan_points(task: str | Path, hand: str, ranges: Sequence[ParamRange], points: Sequence[dict[str, float]],
                scene: str | None = None, overrides: Sequence[str] = (), **options: bool) -> list[Plan]:
    """A plan per point (the values through ``--set``); the first that cannot run raises
    `SweepInputError` with its message."""
    by_name = {r.name: r for r in ranges}
    plans = []
    for values in points:
        sets = [*overrides, *(by_name[k].setting(v) for k, v in values.items())]
        p = plan(task, hand, scene, overrides=sets, **options)
        if p.problem is not None:
            raise SweepInputError(_problem(p))
        plans.append(p)
    return plans


def _problem(p: Plan) -> str:
    first = next((d for d in p.diagnostics if d.is_error), None)
    where = f" ({first.span}: {first.message})" if first is not None and first.span is not None else ""
    return f"{p.message}{where}"


def run_points(plans: Sequence[Plan], ranges: Sequence[ParamRange], points: Sequence[dict[str, float]], *,
               seed: int, trials: int, faults: "FaultProfile | None" = None, engine: str = "local",
               jobs: int = 1, address: str | None = None, out: str | Path | None = None, resume: bool = False,
               on_trial: Callable[[dict[str, float], TrialResult], None] | None = None,
               eng: Any = None, **limits: float) -> SweepResult:
    """Every point's trials over seeds ``seed .. seed + trials - 1`` on one engine (or
    `eng`, an open one); with `out`, journalled and resumable like `run_trials`."""
    base = plans[0]
    by_name = {r.name: r for r in ranges}
    journal = None
    if out is not None:
        ident = identity(base, faults, limits, kind="sweep", grid=[r.to_dict() for r in ranges])
        ident["set"] = [s for s in base.overrides if s.split("=", 1)[0].strip() not in by_name]
        journal = Journal(out, ident, resume)
    pts = [Point(dict(v), tuple(by_name[k].setting(x) for k, x in v.items())) for v in points]
    index = {_key(pt.values): i for i, pt in enumerate(pts)}
    got: dict[tuple[int, int], TrialResult] = {}
    if journal is not None:
        for row in journal.rows:
            i = index.get(_key(row.get("values") or {}))
            s = int(row["seed"])
            if i is not None and seed <= s < seed + trials:
                got.setdefault((i, s), _result(row))
    resumed = len(got)
    jobs_ = []
    for i, p in enumerate(plans):
        spec = spec_of(p, faults, **limits)
        jobs_ += [Job((i, s), spec, s) for s in range(seed, seed + trials) if (i, s) not in got]
    workers = max(1, min(jobs, len(jobs_))) if jobs > 1 else 1

    def finish(job: Job, r: TrialResult) -> None:
        got[job.key] = r
        i = job.key[0]
        if journal is not None:
            journal.add(r, values=pts[i].values)
        if on_trial is not None:
            on_trial(pts[i].values, r)

    t0 = time.perf_counter()
    interrupted = False
    try:
        if jobs_:
            if eng is not None:
                eng.run(jobs_, finish)
            else:
                with open_engine(engine, workers, address=address) as e:
                    e.run(jobs_, finish)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if journal is not None:
            journal.close()
    for (i, s), r in sorted(got.items()):
        pts[i].results.append(r)
    res = SweepResult(base.task, base.hand, base.scene.name if base.scene else "", seed, trials, list(ranges), pts,
                      faults=faults.name if faults is not None else None, engine=engine, jobs=workers,
                      elapsed=time.perf_counter() - t0, resumed=resumed, interrupted=interrupted,
                      overrides=tuple(s for s in base.overrides if s.split("=", 1)[0].strip() not in by_name))
    if interrupted:
        raise Interrupted(res)
    return res


def _key(values: dict[str, Any]) -> tuple:
    return tuple(sorted((k, round(float(v), 9)) for k, v in values.items()))


def write_sweep_out(out: str | Path, result: SweepResult, text: str) -> list[Path]:
    """``trials.jsonl`` (point by point, seed order), ``sweep.json``, ``summary.txt`` and,
    with matplotlib, ``success.png`` (success against one parameter with its 95 % band,
    a heat map for two)."""
    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)
    rows = {(_key(p.values), r.seed): {"values": p.values, **r.to_dict()} for p in result.points for r in p.results}
    for row in _read_rows(d / JOURNAL):  # journalled trials outside this sweep's seeds stay
        rows.setdefault((_key(row.get("values") or {}), int(row["seed"])), row)
    written = [_write_lines(d / JOURNAL, (json.dumps(rows[k]) for k in sorted(rows)))]
    written.append(_write_text(d / "sweep.json", json.dumps(result.to_dict(), indent=2) + "\n"))
    if len(result.ranges) in (1, 2):
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            text += "\n(no plot: matplotlib is not installed)"
        else:
            written.append(save_grid_plot(d / "success.png", result))
    else:
        text += "\n(no plot: it is drawn for one or two parameters)"
    written.append(_write_text(d / "summary.txt", text + "\n"))
    return written


def save_grid_plot(path: str | Path, result: SweepResult) -> Path:
    """Success rate against one parameter with its 95 % Wilson band, or a heat map of it
    over two."""
    from primdsl.sim.plot import _pyplot

    plt = _pyplot()
    fig = plt.figure(figsize=(7.0, 4.8), layout="constrained")
    ax = fig.subplots()
    rs = result.ranges
    label = [f"{r.name} ({r.unit})" if r.unit else r.name for r in rs]
    if len(rs) == 1:
        xs = [p.values[rs[0].name] for p in result.points]
        rate = [p.successes / p.trials if p.trials else math.nan for p in result.points]
        band = [wilson(p.successes, p.trials) for p in result.points]
        ax.fill_between(xs, [b[0] for b in band], [b[1] for b in band], color="tab:blue", alpha=0.2,
                        label="95 % Wilson interval")
        ax.plot(xs, rate, "o-", color="tab:blue", label="success rate")
        ax.set_xlabel(label[0])
        ax.set_ylabel("success rate")
        ax.set_ylim(-0.02, 1.02)
        ax.legend(loc="best", fontsize=8)
    else:
        xv, yv = rs[1].values(), rs[0].values()
        grid_ = [[math.nan] * len(xv) for _ in yv]
        for p in result.points:
            i, j = yv.index(p.values[rs[0].name]), xv.index(p.values[rs[1].name])
            grid_[i][j] = p.successes / p.trials if p.trials else math.nan
        im = ax.imshow(grid_, origin="lower", aspect="auto", vmin=0.0, vmax=1.0, cmap="RdYlGn")
        ax.set_xticks(range(len(xv)), [fmt_value(v) for v in xv])
        ax.set_yticks(range(len(yv)), [fmt_value(v) for v in yv])
        for i in range(len(yv)):
            for j in range(len(xv)):
                if not math.isnan(grid_[i][j]):
                    ax.text(j, i, f"{100 * grid_[i][j]:.0f} %", ha="center", va="center", fontsize=8)
        ax.set_xlabel(label[1])
        ax.set_ylabel(label[0])
        fig.colorbar(im, ax=ax, label="success rate")
    ax.set_title(f"{result.task} on {result.hand}, faults {result.faults or 'none'}, "
                 f"{result.trials} seeds per point", fontsize=10)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
