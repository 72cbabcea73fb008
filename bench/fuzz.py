"""Fuzzing the front end: generated and mutated task files through check, fmt, report, compile.

    python bench/fuzz.py [--inputs 100000] [--jobs 2] [--seed 0] [--hypothesis-share 0.2]
                         [--crashes bench/fuzz_crashes] [--format text|json]

Every input goes through, in-process, what the CLI commands do:

* check: ``api.loads(text)`` (parse, imports, every check pass, the lowering's checks), the
  rendered diagnostics and their JSON; every diagnostic must have a location (a span);
* fmt: what ``primdsl fmt`` does for a file that parsed: ``formatter.format_task``, and the
  formatted text must parse back to the same IR (``Unprintable`` is fmt's documented refusal);
* report: for a document that checks clean, ``primdsl.analysis.report(doc, hands)`` as JSON
  and text (every 4th input against two shipped hand profiles);
* compile: for a document that checks clean, ``api.lower_document(doc)`` and the program's
  JSON and listing, and (every 4th input) ``lower_document(doc, hand=...)`` against two
  hand profiles, as ``primdsl compile --hand`` does; its diagnostics need locations too;
* profile (every 5th rng input): a generated hand profile (a shipped one mutated: values
  of other types, keys dropped or doubled, arrays and ``coupled`` nested deep, UTF-16)
  loaded as ``--hand`` loads it (``ProfileError`` is its refusal), and for a clean
  document the report and ``compile --hand`` against it;
* dryrun (every 3rd rng input that compiles): ``primdsl dryrun --story`` with a generated
  story (readings and search profiles of the task's states and fingers, broken now and
  then: wrong lengths and types, unknown names, nan and inf, negative times, arrays nested
  deep, other encodings), cut at ``DRYRUN_MAX`` simulated seconds; ``StoryError`` is its
  refusal, anything else a crash.

A *finding* is an exception in any stage (``crash``), a diagnostic without a location
(``no_location``), formatted text that does not read back (``fmt_roundtrip``), an input
that takes more than a second (``slow``) or more than `HANG` seconds (``hang``, cut off by
an alarm). Each finding is minimised (lines, then characters, keeping the same stage and
exception type) and written as a reproducer ``<kind>-<stage>-<hash>.prim`` with a sidecar
``.txt`` (the traceback) into ``--crashes``.

Inputs (all reproducible: input i of seed S comes from ``random.Random(f"{S}:{i}")``, the
hypothesis share from hypothesis's own seeded generation):

* ``generated``: grammar- and vocabulary-aware task files from scratch (declared fingers and
  faces, built-in and Michelman primitives with their parameters, specs, motions, guards,
  transitions, failures), with edge-case numbers and units now and then;
* ``token``: token-level mutations of ``tasks/*.prim`` and the shipped library (a token
  replaced by another of its class from the corpus, numbers by edge values, deletions,
  duplications, swaps, grammar keywords inserted);
* ``line``: line and block mutations (delete, duplicate, swap, move, splice a line of another
  file, drop or duplicate a ``{...}`` block);
* ``char``: byte-level noise (deletions, insertions of arbitrary and control characters);
* ``stress``: what an independent fuzzer found: comment banners (``# # #``, ``####``,
  trailing spaces, CRLF), long parameter chains and cycles, huge numbers (``1e309``) and
  unit exponents (``mm^-400``), speeds, timeouts and forces that are not positive,
  expressions nested past the limit, a lone surrogate in a string;
* hypothesis: ``tests/strategies.py``'s valid IR tasks (``tasks()``, printed by the formatter)
  and its ``mutations(source)`` of the task files, and the generators above driven by
  ``st.randoms()`` (so a failure shrinks).

The short version runs in CI (``tests/test_fuzz_short.py``, seconds).
"""
from __future__ import annotations

import argparse
import hashlib
import json
import multiprocessing as mp
import random
import signal
import sys
import time
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable

ROOT = Path(__file__).resolve().parents[1]
for _p in (ROOT, ROOT / "tests", ROOT / "bench"):
    if str(_p) not in sys.path:
        sys.path.insert(0, str(_p))

SLOW = 1.0  # s: an input slower than this is a finding
HANG = 10.0  # s: cut off by an alarm
DRYRUN_MAX = 20.0  # simulated s: a generated story's dry run is cut off here
DRYRUN_SLOW = 5.0  # s: a dry run slower than this is a finding
STORY_EVERY = 3  # every 3rd rng input that compiles is dry-run with a generated story
PROFILE_EVERY = 5  # every 5th is checked against a generated hand profile
FUZZ_PATH = "fuzz.prim"  # the path inputs are loaded under (imports resolve from the cwd)
HANDS = [ROOT / "hand_profiles" / "utah_mit.toml", ROOT / "hand_profiles" / "fig6_minimal.toml"]

from fuzz_inputs import CORPUS_FILES, GENERATORS, Corpus, gen_profile, gen_story, gen_stress, gen_task, input_of  # noqa: E402,F401


# ---------------------------------------------------------------------- the pipeline
@dataclass
class Finding:
    kind: str  # crash, no_location, fmt_roundtrip, slow, hang
    stage: str  # check, fmt, report, compile, all
    message: str
    text: str
    seconds: float = 0.0
    exc_type: str = ""
    detail: str = ""  # traceback


@dataclass
class Outcome:
    seconds: float
    stages: list[str] = field(default_factory=list)  # the stages the input reached
    findings: list[Finding] = field(default_factory=list)


class _Hang(Exception):
    pass


def _alarm(signum: int, frame: Any) -> None:  # pragma: no cover - only on a hang
    raise _Hang(f"the input took more than {HANG:g} s")


_PROFILES: list[Any] | None = None


def _profiles() -> list[Any]:
    global _PROFILES
    if _PROFILES is None:
        from primdsl.hands import load_profile

        _PROFILES = [load_profile(p) for p in HANDS]
    return _PROFILES


def _scratch(name: str, data: bytes) -> Path:
    """A file of this process's scratch directory (stories and profiles are read from files)."""
    global _SCRATCH
    if _SCRATCH is None:
        import atexit
        import shutil
        import tempfile

        _SCRATCH = Path(tempfile.mkdtemp(prefix="primdsl-fuzz-"))
        atexit.register(shutil.rmtree, _SCRATCH, True)
    path = _SCRATCH / name
    path.write_bytes(data)
    return path


_SCRATCH: Path | None = None


def _dry_run(program: Any, story: bytes) -> str:
    """`primdsl dryrun --story` of a compiled program with a generated story, cut at
    `DRYRUN_MAX` simulated seconds; a `StoryError` is the documented refusal."""
    from primdsl.runtime import ScriptedBackend, StoryError, default_story, load_story, run_program

    try:
        chosen = load_story(_scratch("story.toml", story), default_story(program), program)
    except StoryError:
        return "refused"
    backend = ScriptedBackend(program.fingers, chosen, control_period=0.002, ramps=True)
    return run_program(program, backend, max_time=DRYRUN_MAX).to_dict().get("outcome", "ran")


def _profile_stage(doc: Any, profile: bytes) -> None:
    """A generated hand profile: loaded (`ProfileError` is the documented refusal), then,
    for a document that checks clean, the report and `compile --hand` against it."""
    from primdsl import api
    from primdsl.analysis import report
    from primdsl.hands import load_profile
    from primdsl.hands.profile import ProfileError

    path = _scratch("hand.toml", profile)
    try:
        prof = load_profile(path)
    except ProfileError:
        return
    if doc.ok:
        report(doc, [prof]).to_text()
        api.lower_document(doc, hand=str(path))


def exercise(text: str, *, hands: bool = False, alarm: bool = False, retime: bool = True,
             story: bytes | None = None, profile: bytes | None = None) -> Outcome:
    """check, fmt, report and compile one input; every problem is a `Finding`. An input
    slower than `SLOW` is run once more and judged by the faster run (the machine is
    shared: one slow run may be another process's doing). With `story`, a program that
    compiled is also dry-run with it (its time is judged apart, against `DRYRUN_SLOW`);
    with `profile`, a generated hand profile is loaded and the document checked against it."""
    from primdsl import api
    from primdsl.analysis import report
    from primdsl.formatter import Unprintable, canonical_order, format_task
    from primdsl.loader import load_text

    out = Outcome(0.0)
    t0 = time.perf_counter()
    stage = "check"

    def no_loc(diags: list[Any], where: str) -> None:
        for d in diags:
            if d.span is None:
                out.findings.append(Finding("no_location", where, f"{d.code}: {d.message}", text))

    if alarm:
        signal.signal(signal.SIGALRM, _alarm)
        signal.setitimer(signal.ITIMER_REAL, HANG)
    program = None
    try:
        doc = api.loads(text, FUZZ_PATH)
        doc.render()
        json.dumps([d.to_dict() for d in doc.diagnostics])
        no_loc(doc.diagnostics, "check")
        out.stages.append("check")
        if doc.parsed and doc.task is not None:
            stage = "fmt"
            try:
                formatted = format_task(doc.task, doc.comments, doc.blank_lines)
            except Unprintable:
                formatted = None
            if formatted is not None:
                again = load_text(formatted, FUZZ_PATH, check=False)
                if not again.parsed or again.task != canonical_order(doc.task):
                    why = _difference(doc.task, again.task if again.parsed else None)
                    out.findings.append(Finding("fmt_roundtrip", "fmt", f"the formatted text does not read back the same: {why}",
                                                text, exc_type=why))
            out.stages.append("fmt")
        if doc.ok:
            stage = "report"
            r = report(doc, _profiles() if hands else ())
            r.to_json()
            r.to_text()
            out.stages.append("report")
            stage = "compile"
            program, diags = api.lower_document(doc)
            no_loc(diags, "compile")
            if program is not None:
                api.program_json(program)
                api.program_text(program)
                out.stages.append("compiled")
            if hands:  # primdsl compile --hand: the program checked against each hand
                for h in HANDS:
                    _, diags = api.lower_document(doc, hand=str(h))
                    no_loc(diags, "compile")
        if profile is not None:
            stage = "profile"
            _profile_stage(doc, profile)
            out.stages.append("profile")
        if story is not None and doc.ok and program is not None:
            stage = "dryrun"
            t1 = time.perf_counter()
            _dry_run(program, story)
            dry = time.perf_counter() - t1
            t0 += dry  # judged apart
            out.stages.append("dryrun")
            if dry > DRYRUN_SLOW:
                out.findings.append(Finding("slow", "dryrun", f"the dry run took {dry:.2f} s", text, dry, detail=story.decode("utf-8", "replace")))
    except _Hang as exc:
        out.findings.append(Finding("hang", stage, str(exc), text, exc_type="hang"))
    except Exception as exc:
        extra = {"dryrun": story, "profile": profile}.get(stage)
        detail = traceback.format_exc() + (f"\n--- the {stage} input:\n{extra.decode('utf-8', 'replace')}" if extra else "")
        out.findings.append(Finding("crash", stage, f"{type(exc).__name__}: {exc}", text,
                                    exc_type=type(exc).__name__, detail=detail))
    finally:
        if alarm:
            signal.setitimer(signal.ITIMER_REAL, 0)
    out.seconds = time.perf_counter() - t0
    if out.seconds > SLOW and retime and not any(f.kind == "hang" for f in out.findings):
        out.seconds = min(out.seconds, exercise(text, hands=hands, alarm=alarm, retime=False, profile=profile).seconds)
    if out.seconds > SLOW and not any(f.kind == "hang" for f in out.findings):
        out.findings.append(Finding("slow", "all", f"{out.seconds:.2f} s", text, out.seconds))
    for f in out.findings:
        f.seconds = out.seconds
    return out


def _strip_spans(v: Any) -> Any:
    if isinstance(v, dict):
        return {k: _strip_spans(x) for k, x in v.items() if k != "span"}
    if isinstance(v, list):
        return [_strip_spans(x) for x in v]
    return v


def _difference(a: Any, b: Any) -> str:
    """What differs between the IR of an input and of its formatted text."""
    from primdsl import ir

    if b is None:
        return "does not parse"
    ja, jb = (_strip_spans(json.loads(ir.to_json(t))) for t in (a, b))
    keys = [k for k in ja if ja.get(k) != jb.get(k)]
    if keys == ["transitions"] and set(map(json.dumps, ja["transitions"])) == set(map(json.dumps, jb["transitions"])):
        return "transitions regrouped"  # reordered, or repeated under a state declared twice
    return "differs in " + ", ".join(keys)


#: findings of bugs already reported but not yet fixed, by name: the test that records each
#: (an xfail test in tests/test_fuzz_short.py) and a predicate that recognises a finding as
#: an instance of it. Empty: the four bugs the first long run found (KeyError 'palm', H002
#: without a location, fmt regrouping transitions, slow recovery) are fixed, and the tests at
#: the end of tests/test_fuzz_short.py keep them fixed; so are the second fuzzer's
#: (tests/front/test_limits.py, and the story and hand profile cases there).
KNOWN_BUGS: dict[str, tuple[str, Callable[[Any], bool]]] = {}


def known_bug(f: Finding | dict[str, Any]) -> str | None:
    """The known bug (a name of `KNOWN_BUGS`) a finding is an instance of, or None for a
    new one."""
    get = f.get if isinstance(f, dict) else lambda k: getattr(f, k)
    for name, (_, matches) in KNOWN_BUGS.items():
        if matches(get):
            return name
    return None


def _same(f: Finding) -> Callable[[str], bool]:
    def test(text: str) -> bool:
        o = exercise(text, hands=f.stage == "report", alarm=True)
        return any(g.kind == f.kind and g.stage == f.stage and g.exc_type == f.exc_type for g in o.findings)
    return test


def minimise(text: str, still_fails: Callable[[str], bool], budget: int = 300) -> str:
    """Delta debugging: drop chunks of lines, then of characters, while it still fails."""
    calls = 0
    for unit in ("lines", "chars"):
        parts = text.split("\n") if unit == "lines" else list(text)
        join = "\n".join if unit == "lines" else "".join
        n = 2
        while len(parts) >= 2 and calls < budget:
            size = max(1, len(parts) // n)
            for start in range(0, len(parts), size):
                cand = parts[:start] + parts[start + size:]
                calls += 1
                if cand and still_fails(join(cand)):
                    parts = cand
                    n = max(n - 1, 2)
                    break
                if calls >= budget:
                    break
            else:
                if size == 1:
                    break
                n = min(len(parts), n * 2)
        text = join(parts)
    return text


def save_reproducer(f: Finding, where: Path, budget: int = 300) -> Path:
    """Minimise a finding's input (at most `budget` runs) and write it with its traceback."""
    where.mkdir(parents=True, exist_ok=True)
    small = minimise(f.text, _same(f), budget) if f.kind in ("crash", "no_location", "fmt_roundtrip") else f.text
    h = hashlib.sha1(small.encode("utf-8", "surrogatepass")).hexdigest()[:10]
    path = where / f"{f.kind}-{f.stage}-{h}.prim"
    path.write_text(small, encoding="utf-8", errors="surrogatepass")
    path.with_suffix(".txt").write_text(f"{f.kind} in {f.stage}: {f.message}\n{f.seconds:.3f} s\n\n{f.detail}",
                                        encoding="utf-8")
    return path


# ---------------------------------------------------------------------- runs
@dataclass
class Stats:
    inputs: int = 0
    seconds: float = 0.0  # summed per-input time
    by_generator: dict[str, int] = field(default_factory=dict)
    reached: dict[str, int] = field(default_factory=dict)
    slowest: float = 0.0
    slowest_input: str = ""
    slowest_generator: str = ""
    findings: list[dict[str, Any]] = field(default_factory=list)

    def add(self, gen: str, text: str, o: Outcome) -> None:
        self.inputs += 1
        self.seconds += o.seconds
        self.by_generator[gen] = self.by_generator.get(gen, 0) + 1
        for s in o.stages:
            self.reached[s] = self.reached.get(s, 0) + 1
        if o.seconds > self.slowest:
            self.slowest, self.slowest_input, self.slowest_generator = o.seconds, text, gen
        for f in o.findings:
            self.findings.append({**asdict(f), "generator": gen})

    def merge(self, other: "Stats") -> None:
        self.inputs += other.inputs
        self.seconds += other.seconds
        for d, od in ((self.by_generator, other.by_generator), (self.reached, other.reached)):
            for k, v in od.items():
                d[k] = d.get(k, 0) + v
        if other.slowest > self.slowest:
            self.slowest, self.slowest_input, self.slowest_generator = other.slowest, other.slowest_input, other.slowest_generator
        self.findings += other.findings


def extras_of(seed: int, i: int, text: str) -> tuple[bytes | None, bytes | None]:
    """The generated story and hand profile that go with input i of seed `seed` (or None)."""
    rng = random.Random(f"{seed}:{i}:extras")
    story = gen_story(rng, text) if i % STORY_EVERY == 0 else None
    profile = gen_profile(rng) if i % PROFILE_EVERY == 0 else None
    return story, profile


def run_rng(seed: int, start: int, count: int, hands_every: int = 4) -> Stats:
    """Inputs ``start .. start + count - 1`` of `seed` from the rng-driven generators."""
    corpus = Corpus.load()
    st = Stats()
    for i in range(start, start + count):
        gen, text = input_of(seed, i, corpus)
        story, profile = extras_of(seed, i, text)
        st.add(gen, text, exercise(text, hands=i % hands_every == 0, alarm=True, story=story, profile=profile))
    return st


def _cache_strategies(S: Any) -> None:
    """tests/strategies.py builds its strategies anew inside every draw (about 4 s an
    example here); the builders are pure, so caching them gives the same distribution
    some 30 times faster. Applied to the module object, not the file."""
    import functools

    if getattr(S, "_fuzz_cached", False):
        return
    for name in ("numbers", "refs", "exprs", "atoms", "nots", "conds", "actions", "isolations", "guards", "points",
                 "motions", "senses", "steps", "assigns", "settings", "spec_rows", "states", "mutations"):
        if callable(getattr(S, name, None)):
            setattr(S, name, functools.lru_cache(maxsize=None)(getattr(S, name)))
    S._fuzz_cached = True


def run_hypothesis(seed: int, count: int) -> Stats:
    """About `count` inputs from hypothesis: valid IR tasks printed by the formatter, the
    task files' mutations (tests/strategies.py), and the generators driven by st.randoms()."""
    from hypothesis import HealthCheck, Phase, given, settings
    from hypothesis import seed as hseed
    from hypothesis import strategies as hs

    import strategies as S
    from primdsl.formatter import Unprintable, format_task

    _cache_strategies(S)
    corpus = Corpus.load()
    st = Stats()

    def cfg(share: float) -> Any:
        return settings(max_examples=max(1, int(count * share)), deadline=None, database=None,
                        phases=[Phase.generate], suppress_health_check=list(HealthCheck))

    @hseed(seed)
    @cfg(0.15)
    @given(S.tasks())
    def from_ir(task: Any) -> None:
        try:
            text = format_task(task)
        except Unprintable:
            return
        st.add("hyp_ir", text, exercise(text, alarm=True))

    @hseed(seed + 1)
    @cfg(0.35)
    @given(hs.integers(0, len(corpus.texts) - 1).flatmap(lambda k: S.mutations(corpus.texts[k])))
    def from_mutations(text: str) -> None:
        st.add("hyp_mutation", text, exercise(text, alarm=True))

    @hseed(seed + 2)
    @cfg(0.5)
    @given(hs.randoms(use_true_random=False), hs.sampled_from(sorted(GENERATORS)))
    def from_randoms(rng: random.Random, gen: str) -> None:
        text = GENERATORS[gen](rng, corpus)
        st.add(f"hyp_{gen}", text, exercise(text, alarm=True))

    for f in (from_ir, from_mutations, from_randoms):
        f()
    return st


def _job(args: tuple[str, int, int, int]) -> Stats:
    kind, seed, start, count = args
    return run_hypothesis(seed + start, count) if kind == "hyp" else run_rng(seed, start, count)


def fuzz(inputs: int, jobs: int = 2, seed: int = 0, hypothesis_share: float = 0.1,
         chunk: int = 2000, progress: bool = False) -> tuple[Stats, float]:
    """Run `inputs` inputs over `jobs` processes; returns the merged stats and wall seconds."""
    n_hyp = int(inputs * hypothesis_share)
    work: list[tuple[str, int, int, int]] = []
    for k in range(0, n_hyp, chunk):
        work.append(("hyp", seed, k, min(chunk, n_hyp - k)))
    for k in range(0, inputs - n_hyp, chunk):
        work.append(("rng", seed, k, min(chunk, inputs - n_hyp - k)))
    total = Stats()
    t0 = time.perf_counter()
    ctx = mp.get_context("forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn")
    with ctx.Pool(jobs) as pool:
        for st in pool.imap_unordered(_job, work):
            total.merge(st)
            if progress:
                el = time.perf_counter() - t0
                print(f"  {total.inputs}/{inputs} inputs, {total.inputs / el:.0f}/s, findings {len(total.findings)}",
                      file=sys.stderr, flush=True)
    return total, time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--inputs", type=int, default=100_000)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--hypothesis-share", type=float, default=0.1)
    ap.add_argument("--crashes", type=Path, default=ROOT / "bench" / "fuzz_crashes")
    ap.add_argument("--format", choices=("text", "json"), default="text")
    ap.add_argument("--out", type=Path, help="also write the JSON here")
    a = ap.parse_args(argv)
    stats, wall = fuzz(a.inputs, a.jobs, a.seed, a.hypothesis_share, progress=a.format == "text")
    repro: dict[tuple[str, str, str], str] = {}
    kinds: dict[str, int] = {}
    known: dict[str, int] = {}
    for f in stats.findings:
        bug = known_bug(f)
        if bug:
            known[bug] = known.get(bug, 0) + 1
        else:
            kinds[f["kind"]] = kinds.get(f["kind"], 0) + 1
        key = (bug, "", "") if bug else (f["kind"], f["stage"], "" if f["kind"] in ("slow", "hang") else
                                          (f["exc_type"] or f["message"][:60]))
        if key not in repro and len(repro) < 30:
            finding = Finding(**{k: f[k] for k in ("kind", "stage", "message", "text", "seconds", "exc_type", "detail")})
            repro[key] = str(save_reproducer(finding, a.crashes))
    res = {"inputs": stats.inputs, "wall_s": round(wall, 1), "inputs_per_s": round(stats.inputs / wall, 1),
           "jobs": a.jobs, "seed": a.seed, "by_generator": stats.by_generator, "reached": stats.reached,
           "slowest_s": round(stats.slowest, 4), "slowest_generator": stats.slowest_generator,
           "slowest_input": stats.slowest_input, "findings": kinds, "known_bugs": known,
           "reproducers": sorted(repro.values())}
    if a.out:
        a.out.write_text(json.dumps(res, indent=2) + "\n", encoding="utf-8")
    if a.format == "json":
        print(json.dumps(res, indent=2))
    else:
        print(f"{res['inputs']} inputs in {res['wall_s']} s ({res['inputs_per_s']}/s, {a.jobs} jobs); "
              f"by generator {res['by_generator']}")
        print(f"reached: {res['reached']}")
        print(f"slowest input: {res['slowest_s']} s ({res['slowest_generator']})")
        print(f"new findings: {kinds or 'none'}; known bugs: {known or 'none'}")
        for r in res["reproducers"]:
            print(f"  reproducer: {r}")
    return 1 if kinds else 0


if __name__ == "__main__":
    sys.exit(main())
