"""The benchmark suite: every ratio the project tracks, in one run, written to bench/results.md.

    python bench/run.py [--quick] [--format text|json] [--trials N] [--towel-trials N]
                        [--out FILE.md] [--json FILE.json]

Measures, each as a ratio of two timings taken in this run on this machine:

* ``check_latency_ratio``: wall of ``primdsl check tasks/towel_picking.prim`` (a new
  process) over the wall of ``python -c "import lark, pydantic"`` (medians of interleaved
  runs; beside it every pair's own ratio (min, median, max) and the load average around it);
* ``frontend_ratio``: the front end in-process (``api.loads``: parse, IR, imports, every
  check, the lowering's checks) over a bare Lark LALR parse (the same grammar and line
  continuation, no positions, no IR) of the same corpus, ``tasks/*.prim`` (best of rounds);
* ``sim_overhead_ratio_cap`` / ``sim_overhead_ratio_towel``: wall of the interpreted episode
  over a bare mj_step replay of its recorded controls (`bench/cap.py`'s and
  `bench/towel.py`'s ``overhead``: `bench/replay.py`; per seed the best of three
  interleaved run/replay pairs), summed over a few seeds (towel: fig6_minimal); beside
  it both parts in us per tick (the replay's, the run's excess over it), the spread of
  every interleaved pair's own ratio (min, median, max) and the load average around it;
* ``sim_overhead_ratio_cap_articulated``: the same for the cap on the articulated Allegro
  (`primdsl.sim.articulated`, with ``--tip-sensors``; three seeds, one with ``--quick``);
* ``jobs_speedup``: trials per second of a cap sweep with ``jobs=2`` over ``jobs=1`` (the
  same seeds; the fork server already running, as after the first sweep of a process;
  the median of interleaved pairs), with what bounds it: how much slower a trial runs
  while two run at once, and how busy the sweep keeps its workers;
* ``success``: per task, hand and fault profile (``none`` and ``default``): trials,
  successes, rate, 95 % Wilson interval, failure classes, and the failures that are not
  classified (`primdsl.sim.run.Summary.unclassified`). Cells run with two jobs.

``--quick`` (a few minutes): 20 cap and 6 towel trials per cell, fewer repetitions; the
full run: 200 trials per cell. Only a full run writes the committed bench/results.md and
bench/results.json; a quick or smaller run writes `bench/out/` (not committed). The load average is recorded with the
numbers: the machine's two cores are shared, and every timing ratio suffers from other
work on it.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from primdsl.sim.run import plan, simulator_version, wilson  # noqa: E402
from primdsl.sim.sweep import run_trials  # noqa: E402

TASKS = {"childproof_cap": ROOT / "tasks" / "childproof_cap.prim", "towel_picking": ROOT / "tasks" / "towel_picking.prim"}
HANDS = {"childproof_cap": ["utah_mit"], "towel_picking": ["fig6_minimal", "yaskawa_4f"]}
PROFILES = ["none", "default"]


#: the sections of bench/results.md that other scripts write (bench/articulated.py,
#: bench/scenes.py), kept as they are when this one rewrites the file
OTHER_SECTIONS = ("articulated", "scenes")

#: the articulated Allegro of `sim_overhead_ratio_cap_articulated` (with its added tip sensors)
ALLEGRO = "hand_profiles/models/wonik_allegro/right_hand.xml"


def _hand(name: str) -> Path:
    return ROOT / name if name.endswith(".xml") else ROOT / "hand_profiles" / f"{name}.toml"


def _load() -> list[float]:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:  # pragma: no cover
        return []


def _env() -> dict[str, str]:
    """This environment without PYTHONDONTWRITEBYTECODE: with it, every new process
    compiles primdsl's modules again, which is not what a user's check costs."""
    return {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def _walls(cmds: list[list[str]], reps: int) -> list[list[float]]:
    """Wall seconds of each command, `reps` times, interleaved (a b a b ...), so that a
    change of the machine's load falls on both alike."""
    env = _env()
    walls: list[list[float]] = [[] for _ in cmds]
    for _ in range(reps):
        for k, cmd in enumerate(cmds):
            t0 = time.perf_counter()
            subprocess.run(cmd, cwd=ROOT, check=False, capture_output=True, env=env)
            walls[k].append(time.perf_counter() - t0)
    return walls


def check_latency(reps: int) -> dict[str, Any]:
    exe = Path(sys.executable).with_name("primdsl")
    check = [str(exe)] if exe.exists() else [sys.executable, "-m", "primdsl"]
    check += ["check", "tasks/towel_picking.prim"]
    base = [sys.executable, "-c", "import lark, pydantic"]
    _walls([check, base], 1)  # warm the file cache and the bytecode caches
    load0 = _load()
    wc, wb = _walls([check, base], reps)
    c, b = statistics.median(wc), statistics.median(wb)
    pairs = sorted(x / y for x, y in zip(wc, wb))  # each interleaved pair's own ratio
    return {"check_s": round(c, 4), "import_lark_pydantic_s": round(b, 4), "ratio": round(c / b, 3), "reps": reps,
            "pair_ratios": [round(pairs[0], 3), round(statistics.median(pairs), 3), round(pairs[-1], 3)],
            "load": [load0, _load()]}


def frontend(rounds: int) -> dict[str, Any]:
    from lark import Lark

    from primdsl import api, syntax

    texts = [(str(p), p.read_text(encoding="utf-8")) for p in sorted((ROOT / "tasks").glob("*.prim"))]
    cont = getattr(syntax, "_Continuation", None)
    post = cont() if cont is not None else None
    bare = Lark(syntax.grammar_text(), parser="lalr", lexer="basic", postlex=post, start="start")

    def lark_pass() -> None:
        for _, t in texts:
            if post is not None:
                post.text = t
            bare.parse(t)

    def front_pass() -> None:
        for path, t in texts:
            doc = api.loads(t, path)
            assert doc.ok, path

    front_pass(), lark_pass()  # warm caches
    best = {}
    for name, fn in (("frontend", front_pass), ("lark", lark_pass)):
        walls = []
        for _ in range(rounds):
            t0 = time.perf_counter()
            fn()
            walls.append(time.perf_counter() - t0)
        best[name] = min(walls)
    return {"frontend_s": round(best["frontend"], 5), "bare_lark_s": round(best["lark"], 5),
            "ratio": round(best["frontend"] / best["lark"], 3), "files": len(texts), "rounds": rounds,
            "bytes": sum(len(t) for _, t in texts)}


def sim_overhead(task: str, hand: str, seeds: list[int], **plan_kw: Any) -> dict[str, Any]:
    from replay import overhead

    p = plan(TASKS[task], _hand(hand), **plan_kw)
    if p.problem is not None:
        return {"error": p.message}
    load0 = _load()
    ov = [overhead(p, s) for s in seeds]
    run, rep = sum(o["run_wall"] for o in ov), sum(o["replay_wall"] for o in ov)
    ticks = sum(o["ticks"] for o in ov)
    # every interleaved (run, replay) pair's ratio: how far one pair can be from the best-of
    pairs = sorted(r / q for o in ov for r, q in zip(o["runs"], o["replays"]))
    spread = {"min": round(pairs[0], 3), "median": round(statistics.median(pairs), 3), "max": round(pairs[-1], 3),
              "pairs": len(pairs)}
    return {"task": task, "hand": hand, "seeds": seeds, "run_wall_s": round(run, 4), "replay_wall_s": round(rep, 4),
            "pair_ratio_spread": spread, "load_before": load0, "load_after": _load(),
            "cpu_ratio": round(sum(o["run_cpu"] for o in ov) / sum(o["replay_cpu"] for o in ov), 3),
            "cpu_mj_step_us_per_tick": round(sum(o["replay_cpu"] for o in ov) / ticks * 1e6, 2),
            "cpu_controller_us_per_tick": round(sum(o["run_cpu"] - o["replay_cpu"] for o in ov) / ticks * 1e6, 2),
            "ratio": round(run / rep, 3), "in_run_ratio": round(sum(o["timed_wall"] for o in ov) / sum(o["mj_step_in_run"] for o in ov), 3),
            "ticks": ticks, "mj_step_us_per_tick": round(rep / ticks * 1e6, 2),
            "controller_us_per_tick": round((run - rep) / ticks * 1e6, 2), "method": "bench/replay.py overhead(): best of 3 interleaved run/replay pairs per seed"}


def jobs_speedup(trials: int, seed: int, rounds: int = 1) -> dict[str, Any]:
    """Trials per second of the same cap sweep with two jobs over one.

    `rounds` pairs of sweeps, back to back, in alternating order (1 2, 2 1, ...); the
    ratio is the median of the pairs' ratios (a pair shares the machine's load of its
    minute). Two more figures say where the rest of 2x goes:

    * ``concurrent_slowdown``: the mean wall of a trial while two run at once over its
      wall alone (the same trials, from the two sweeps): what the machine's two shared
      cores lose when both are busy (2 / slowdown is the best a sweep can do here);
    * ``sweep_efficiency``: the trials' summed wall over (jobs x the sweep's elapsed), in
      the two-job sweep: what the sweep's own work (starting workers, sending trials and
      results, the last trial running alone) costs.

    The fork server is started first, as after a process's first sweep."""
    from primdsl.sim.engines.local import prestart

    p = plan(TASKS["childproof_cap"], _hand("utah_mit"))
    prestart()
    run_trials(p, seed, 2, jobs=2)  # the fork server is up and has imported everything
    load0 = _load()
    t1, t2, pairs, slow, eff, same = [], [], [], [], [], True
    for k in range(rounds):
        order = (1, 2) if k % 2 == 0 else (2, 1)
        got = {j: run_trials(p, seed, trials, jobs=j) for j in order}
        one, two = got[1], got[2]
        t1.append(one.elapsed)
        t2.append(two.elapsed)
        pairs.append(one.elapsed / two.elapsed)
        w1, w2 = sum(r.wall_s for r in one.results), sum(r.wall_s for r in two.results)
        slow.append(w2 / w1)
        eff.append(w2 / (2 * two.elapsed))
        same &= [(r.success, r.failure) for r in one.results] == [(r.success, r.failure) for r in two.results]
    ratio = statistics.median(pairs)
    return {"trials": trials, "rounds": rounds, "jobs1_s": [round(x, 2) for x in t1], "jobs2_s": [round(x, 2) for x in t2],
            "pair_ratios": [round(x, 3) for x in pairs], "ratio": round(ratio, 3),
            "best_of_ratio": round(min(t1) / min(t2), 3),
            "jobs1_trials_per_s": round(trials / statistics.median(t1), 3),
            "jobs2_trials_per_s": round(trials / statistics.median(t2), 3),
            "concurrent_slowdown": round(statistics.median(slow), 3),
            "machine_bound": round(2 / statistics.median(slow), 3),
            "sweep_efficiency": round(statistics.median(eff), 3),
            "same_outcomes": same, "load_before": load0, "load_after": _load()}


def success_cell(task: str, hand: str, profile: str, trials: int, seed: int, jobs: int) -> dict[str, Any]:
    from primdsl.sim.faults import get_profile

    p = plan(TASKS[task], _hand(hand))
    if p.problem is not None:
        return {"error": p.message}
    s = run_trials(p, seed, trials, jobs=jobs, faults=get_profile(profile))
    n, k = s.trials, s.successes
    lo, hi = wilson(k, n)
    where: dict[str, list[int]] = {}
    for r in s.results:
        if not r.success:
            where.setdefault(r.failure or "?", []).append(r.seed)
    return {"trials": n, "successes": k, "rate": round(k / n, 4), "ci95": [round(lo, 4), round(hi, 4)],
            "failures": s.failures, "failure_seeds": {c: v[:10] for c, v in where.items()},
            "unclassified": len(s.unclassified()), "wall_s_per_trial": round(s.mean("wall_s"), 3),
            "sim_s_per_trial": round(s.mean("sim_s"), 3), "sweep_s": round(s.elapsed, 1), "seeds": [seed, seed + n - 1]}


#: how much each measurement does: the full run, --quick, and the smoke test of tests/test_bench.py
SIZES = {
    "full": {"check_reps": 15, "frontend_rounds": 40, "cap_seeds": 10, "towel_seeds": 5, "jobs_trials": 40,
             "jobs_rounds": 5, "cap_trials": 200, "towel_trials": 200, "articulated_seeds": 3},
    "quick": {"check_reps": 5, "frontend_rounds": 10, "cap_seeds": 2, "towel_seeds": 1, "jobs_trials": 16,
              "jobs_rounds": 2, "cap_trials": 20, "towel_trials": 6, "articulated_seeds": 1},
    "smoke": {"check_reps": 1, "frontend_rounds": 1, "cap_seeds": 1, "towel_seeds": 0, "jobs_trials": 2,
              "jobs_rounds": 1, "cap_trials": 2, "towel_trials": 0, "articulated_seeds": 0},
}


def measure(quick: bool, trials: int | None, towel_trials: int | None, seed: int = 0,
            progress: bool = True, size: str | None = None) -> dict[str, Any]:
    z = SIZES[size or ("quick" if quick else "full")]

    def say(msg: str) -> None:
        if progress:
            print(f"[{time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)

    t_start = time.perf_counter()
    out: dict[str, Any] = {"quick": quick, "machine": {"cpus": os.cpu_count(), "load_start": _load()},
                           "date": time.strftime("%Y-%m-%d %H:%M"), "simulator": simulator_version()}
    say("check latency")
    cl = check_latency(z["check_reps"])
    say("front end vs bare lark")
    fe = frontend(z["frontend_rounds"])
    say("controller overhead (cap)")
    oc = sim_overhead("childproof_cap", "utah_mit", list(range(z["cap_seeds"])))
    say("controller overhead (towel)")
    ot = sim_overhead("towel_picking", "fig6_minimal", list(range(z["towel_seeds"]))) if z["towel_seeds"] else {}
    say("controller overhead (cap, articulated Allegro)")
    oa = (sim_overhead("childproof_cap", ALLEGRO, list(range(z["articulated_seeds"])), tip_sensors=True)
          if z["articulated_seeds"] else {})
    say("2 jobs against 1")
    js = jobs_speedup(z["jobs_trials"], 1000, z["jobs_rounds"])
    out.update({"check_latency_ratio": cl["ratio"], "frontend_ratio": fe["ratio"],
                "sim_overhead_ratio_towel": ot.get("ratio"), "sim_overhead_ratio_cap": oc.get("ratio"),
                "sim_overhead_ratio_cap_articulated": oa.get("ratio"),
                "jobs_speedup": js["ratio"], "success": {}})
    n_cap = trials or z["cap_trials"]
    n_towel = towel_trials or trials or z["towel_trials"]
    for task, hands in HANDS.items():
        for hand in hands:
            for prof in PROFILES:
                n = n_cap if task == "childproof_cap" else n_towel
                if not n:
                    continue
                say(f"success: {task} on {hand}, faults {prof}, {n} trials")
                cell = success_cell(task, hand, prof, n, seed, jobs=2)
                out["success"].setdefault(task, {}).setdefault(hand, {})[prof] = cell
                say(f"  {cell.get('successes')}/{cell.get('trials')} {cell.get('failures', cell.get('error'))}")
    out["details"] = {"check_latency": cl, "frontend": fe, "sim_overhead_cap": oc, "sim_overhead_towel": ot,
                      "sim_overhead_cap_articulated": oa,
                      "jobs": js}
    out["machine"]["load_end"] = _load()
    out["wall_s"] = round(time.perf_counter() - t_start, 1)
    return out


def _pct(x: float) -> str:
    return f"{100 * x:.1f} %"


def markdown(m: dict[str, Any]) -> str:
    d = m["details"]
    cl, fe, oc, ot, js = d["check_latency"], d["frontend"], d["sim_overhead_cap"], d["sim_overhead_towel"], d["jobs"]
    lines = [
        "# Benchmark results",
        "",
        f"Generated by `python bench/run.py{' --quick' if m['quick'] else ''}` on {m['date']} "
        f"({m['machine']['cpus']} CPUs, shared; load average {m['machine']['load_start']} at start, "
        f"{m['machine']['load_end']} at the end; {m['wall_s']} s; {m.get('simulator', 'mujoco')}). "
        "Do not edit: run it again.",
        "",
        "## Ratios",
        "",
        "| measure | ratio | what was timed |",
        "|---|---:|---|",
        f"| `check_latency_ratio` | {m['check_latency_ratio']:.2f} | `primdsl check tasks/towel_picking.prim` "
        f"{1000 * cl['check_s']:.0f} ms / `python -c \"import lark, pydantic\"` {1000 * cl['import_lark_pydantic_s']:.0f} ms "
        f"(medians of {cl['reps']}) |",
        f"| `frontend_ratio` | {m['frontend_ratio']:.2f} | `api.loads` (parse, IR, checks) {1000 * fe['frontend_s']:.1f} ms / "
        f"bare Lark LALR parse {1000 * fe['bare_lark_s']:.1f} ms, {fe['files']} task files ({fe['bytes']} bytes), best of {fe['rounds']} |",
        f"| `sim_overhead_ratio_cap` | {_r(m['sim_overhead_ratio_cap'])} | interpreted episode / bare mj_step replay (best of 3 interleaved pairs per seed), "
        f"childproof_cap on utah_mit, seeds {_seeds(oc)}: {_us(oc)} (in-run mj_step timer: {_r(oc.get('in_run_ratio'))}) |",
        f"| `sim_overhead_ratio_towel` | {_r(m['sim_overhead_ratio_towel'])} | the same, towel_picking on fig6_minimal, "
        f"seeds {_seeds(ot)}: {_us(ot)} (in-run: {_r(ot.get('in_run_ratio'))}) |",
        f"| `sim_overhead_ratio_cap_articulated` | {_r(m.get('sim_overhead_ratio_cap_articulated'))} | the same, "
        f"childproof_cap on the articulated Allegro ({ALLEGRO} --tip-sensors), seeds {_seeds(d.get('sim_overhead_cap_articulated', {}))}: "
        f"{_us(d.get('sim_overhead_cap_articulated', {}))} |",
        f"| `jobs_speedup` | {m['jobs_speedup']:.2f} | {js['trials']} cap trials with 2 jobs / with 1, median of "
        f"{js['rounds']} pairs {js['pair_ratios']} (sweeps of {js['jobs2_s']} s and {js['jobs1_s']} s; best of each: "
        f"{js['best_of_ratio']:.2f}; same outcomes: {js['same_outcomes']}). A trial runs {js['concurrent_slowdown']:.2f}x "
        f"as long while two run at once as alone, so this machine allows at most {js['machine_bound']:.2f}; the sweep "
        f"keeps its workers busy {_pct(js['sweep_efficiency'])} of the time |",
        "",
        "## Success (95 % Wilson intervals)",
        "",
        "| task | hand | faults | successes | rate | 95 % CI | failures | unclassified | wall s/trial |",
        "|---|---|---|---:|---:|---|---|---:|---:|",
    ]
    for task, hands in m["success"].items():
        for hand, cells in hands.items():
            for prof, c in cells.items():
                if "error" in c:
                    lines.append(f"| {task} | {hand} | {prof} | | | | {c['error']} | | |")
                    continue
                fails = ", ".join(f"{k} {v} (seeds {', '.join(map(str, c['failure_seeds'].get(k, [])[:5]))})"
                                  for k, v in c["failures"].items()) or "none"
                lines.append(f"| {task} | {hand} | {prof} | {c['successes']}/{c['trials']} | {_pct(c['rate'])} | "
                             f"{_pct(c['ci95'][0])} - {_pct(c['ci95'][1])} | {fails} | {c['unclassified']} | "
                             f"{c['wall_s_per_trial']:.2f} |")
    lines += ["", "Fault profiles: `primdsl/sim/faults.toml`; what they inject: docs/reliability.md.", ""]
    return "\n".join(lines)


def _r(x: Any) -> str:
    return f"{x:.2f}" if isinstance(x, (int, float)) else "n/a"


def _us(o: dict[str, Any]) -> str:
    if "mj_step_us_per_tick" not in o:
        return "n/a"
    return (f"{o['mj_step_us_per_tick']:.1f} us of physics and {o['controller_us_per_tick']:.1f} us of "
            f"controller per 1 ms tick, {o['ticks']} ticks" + _spread(o))


def _spread(o: dict[str, Any]) -> str:
    sp = o.get("pair_ratio_spread")
    if not sp:
        return ""
    return (f"; the {sp['pairs']} interleaved pairs' ratios {sp['min']:.2f} / {sp['median']:.2f} / {sp['max']:.2f} "
            f"(min / median / max), load average {o['load_before'][0]} -> {o['load_after'][0]}; in CPU time of the "
            f"thread {o['cpu_ratio']:.2f}: {o['cpu_mj_step_us_per_tick']:.1f} us of physics and "
            f"{o['cpu_controller_us_per_tick']:.1f} us of controller")


def _seeds(o: dict[str, Any]) -> str:
    s = o.get("seeds") or []
    return f"{s[0]}-{s[-1]}" if len(s) > 1 else (str(s[0]) if s else "none")


def keep_sections(text: str, old: str) -> str:
    """`text` followed by the `OTHER_SECTIONS` of the file's `old` content, as they were."""
    for name in OTHER_SECTIONS:
        start, end = f"<!-- {name} -->", f"<!-- /{name} -->"
        if start in old and end in old:
            text = text.rstrip("\n") + "\n\n" + start + old.split(start, 1)[1].split(end, 1)[0] + end + "\n"
    return text


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="a few minutes: fewer trials and repetitions")
    ap.add_argument("--format", choices=("text", "json"), default="text")
    ap.add_argument("--trials", type=int, help="trials per success cell (default 200, --quick 20 cap / 6 towel)")
    ap.add_argument("--towel-trials", type=int, help="trials per towel cell (default: --trials)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, help="the Markdown report (default: bench/results.md for a full run, "
                    "bench/out/results.md for --quick or fewer trials: only a full run writes the committed one)")
    ap.add_argument("--json", type=Path, help="the JSON of the numbers (default beside --out's)")
    a = ap.parse_args(argv)
    full = not a.quick and a.trials is None and a.towel_trials is None
    folder = ROOT / "bench" / ("" if full else "out")
    folder.mkdir(parents=True, exist_ok=True)
    a.out = a.out or folder / "results.md"
    a.json = a.json or folder / "results.json"
    m = measure(a.quick, a.trials, a.towel_trials, a.seed)
    text = markdown(m)
    old = a.out.read_text(encoding="utf-8") if a.out.exists() else ""
    text = keep_sections(text, old)
    a.out.write_text(text, encoding="utf-8")
    a.json.write_text(json.dumps(m, indent=2) + "\n", encoding="utf-8")
    if a.format == "json":
        print(json.dumps(m, indent=2))
    else:
        print(markdown(m))
    return 0


if __name__ == "__main__":
    sys.exit(main())
