"""How the check scales, and how fast it refuses what it must refuse.

    python bench/scale.py [--reps 3] [--format text|json] [--out bench/scale.json]

Each timing is the best of `--reps` runs; the machine's two cores are shared, so the
numbers that matter are ratios taken in this one run, and the load average is recorded
with them.

* ``chain``: a chain of N states (``state sK { Press1(f1) }``, ``transition sK -> sK+1``)
  for N = 1,000 and 10,000: the wall of ``primdsl check`` in a new process and the CPU
  time of ``api.loads`` in this one; ``chain_ratio_10k_1k`` is the 10,000-state CPU time
  over the 1,000-state one (10 for a linear check, 100 for a quadratic one),
  ``chain_10k_check_s`` the wall of checking 10,000 states (the bar: under 3 s) and
  ``chain_10k_check_cpu_s`` its CPU time (what another process's load changes least);
* ``p012``: forty expressions nested too deeply in a 100 kB file (each used to parse the
  whole file again);
* ``comments``: the towel task with a 28-character ``####`` banner and with a line of 20
  ``# `` (each used to cost seconds to minutes), over the towel task as it is;
* ``params``: 5,000 parameters each defined from the next, and a cycle of 300 (M008);
* ``refusals``: ``primdsl check`` of ``/dev/zero`` and of a 200 MB file (F003): wall and
  exit code.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

TOWEL = ROOT / "tasks" / "towel_picking.prim"


def chain(n: int) -> str:
    out = ["task chain", "finger f1", "face 1 normal (0, 0, 1)"]
    out += [f"state s{i} {{ Press1(f1) }}" for i in range(n)]
    out += [f"transition s{i} -> s{i + 1}" for i in range(n - 1)]
    return "\n".join(out) + "\n"


def deep_file(count: int = 40, size: int = 100_000) -> str:
    deep = "(1 N + " * 130 + "1 N" + ")" * 130
    out = ["task deep", "finger f1", "face 1 normal (0, 0, 1)"] + [f"param d{i} = {deep}" for i in range(count)]
    i = 0
    while sum(len(x) + 1 for x in out) < size:
        out.append(f'param q{i} = {i} N "filler of a large file"')
        i += 1
    return "\n".join(out + ["state a { Press1(f1) }"]) + "\n"


def params(n: int, cycle: bool) -> str:
    ps = [f"param p{i} = p{(i + 1) % n if cycle else i + 1} + 1 N" for i in range(n)]
    return "\n".join(["task params", "finger f1", "face 1 normal (0, 0, 1)", *ps, *([] if cycle else [f"param p{n} = 1 N"]),
                      "state a {", "    Press1(f1)", "    set Press1 { force = p0 }", "}"]) + "\n"


def _cli(path: str, reps: int) -> tuple[float, float, int, str]:
    """Best wall and best CPU time (user + system) of `primdsl check PATH` in a new
    process, its exit code and last line. The CPU time is what the load of the machine
    changes least."""
    best, cpu, code, last = float("inf"), float("inf"), -1, ""
    for _ in range(reps):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        p = subprocess.run([sys.executable, "-m", "primdsl", "check", path], capture_output=True, text=True, cwd=ROOT, timeout=600)
        best = min(best, time.perf_counter() - t0)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = min(cpu, r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
        code = p.returncode
        lines = (p.stdout + p.stderr).strip().splitlines()
        last = lines[-1] if lines else ""
    return best, cpu, code, last


def _cpu(text: str, reps: int) -> tuple[float, list[str]]:
    """Best CPU time of `api.loads(text)` in this process, and the codes it reported."""
    from primdsl import api

    best, found = float("inf"), []
    for _ in range(reps):
        t0 = time.process_time()
        doc = api.loads(text, "bench.prim")
        best = min(best, time.process_time() - t0)
        found = sorted({d.code for d in doc.diagnostics})
    return best, found


def measure(reps: int) -> dict[str, Any]:
    from primdsl import api

    api.loads(TOWEL.read_text(encoding="utf-8"), str(TOWEL))  # the parser's tables, loaded once
    out: dict[str, Any] = {"load_avg_before": [round(x, 2) for x in os.getloadavg()]}
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)

        def file(name: str, text: str) -> str:
            p = d / name
            p.write_text(text, encoding="utf-8")
            return str(p)

        rows = {}
        for n in (1000, 10000):
            text = chain(n)
            path = file(f"chain{n}.prim", text)
            wall, check_cpu, code, _ = _cli(path, reps)
            cpu, found = _cpu(text, reps if n > 1000 else 3 * reps)  # the small one: more tries against noise
            rows[n] = {"states": n, "bytes": len(text), "check_wall_s": round(wall, 3), "check_cpu_s": round(check_cpu, 3),
                       "exit": code, "loads_cpu_s": round(cpu, 3), "codes": found}
        out["chain"] = list(rows.values())
        out["chain_ratio_10k_1k"] = round(rows[10000]["loads_cpu_s"] / rows[1000]["loads_cpu_s"], 2)
        out["chain_10k_check_s"] = rows[10000]["check_wall_s"]
        out["chain_10k_check_cpu_s"] = rows[10000]["check_cpu_s"]

        text = deep_file()
        cpu, found = _cpu(text, reps)
        wall, _, code, _ = _cli(file("deep.prim", text), reps)
        out["p012"] = {"bytes": len(text), "loads_cpu_s": round(cpu, 3), "check_wall_s": round(wall, 3), "exit": code, "codes": found}

        towel = TOWEL.read_text(encoding="utf-8")
        k = towel.index("\nstate ")
        base, _ = _cpu(towel, reps)
        out["comments"] = {"towel_cpu_s": round(base, 4)}
        for name, line in (("banner28", "#" * 28), ("hashes20", "# " * 20), ("trailing", "# note" + " " * 40)):
            for nl in ("\n", "\r\n"):
                t = (towel[:k] + "\n" + line + towel[k:]).replace("\n", nl)
                cpu, _ = _cpu(t, reps)
                out["comments"][name + ("_crlf" if nl != "\n" else "")] = round(cpu / base, 2)

        out["params"] = {}
        for name, text in (("chain5000", params(5000, False)), ("cycle300", params(300, True))):
            cpu, found = _cpu(text, reps)
            out["params"][name] = {"loads_cpu_s": round(cpu, 3), "codes": found}

        big = d / "big.prim"
        with open(big, "wb") as fh:  # sparse: 200 MB on paper, no disk
            fh.truncate(200 * 1024 * 1024)
        out["refusals"] = {}
        for name, path in (("dev_zero", "/dev/zero"), ("file_200MB", str(big))):
            if name == "dev_zero" and not os.path.exists(path):
                continue
            wall, _, code, last = _cli(path, 1)
            out["refusals"][name] = {"check_wall_s": round(wall, 3), "exit": code, "last_line": last}
    out["load_avg_after"] = [round(x, 2) for x in os.getloadavg()]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--format", choices=("text", "json"), default="text")
    ap.add_argument("--out", type=Path, help="also write the JSON here")
    a = ap.parse_args(argv)
    m = measure(a.reps)
    if a.out:
        a.out.write_text(json.dumps(m, indent=2) + "\n", encoding="utf-8")
    if a.format == "json":
        print(json.dumps(m, indent=2))
        return 0
    for r in m["chain"]:
        print(f"chain of {r['states']:>6} states ({r['bytes'] // 1000} kB): check {r['check_wall_s']:.2f} s wall "
              f"({r['check_cpu_s']:.2f} s CPU), "
              f"api.loads {r['loads_cpu_s']:.2f} s CPU, exit {r['exit']}")
    print(f"10,000 over 1,000 states (CPU): {m['chain_ratio_10k_1k']} (linear: 10)")
    p = m["p012"]
    print(f"40 x P012 in {p['bytes'] // 1000} kB: api.loads {p['loads_cpu_s']:.2f} s CPU, check {p['check_wall_s']:.2f} s wall")
    print("comment lines in the towel task, over the towel task: " +
          ", ".join(f"{k} {v}" for k, v in m["comments"].items() if k != "towel_cpu_s"))
    print("parameters: " + ", ".join(f"{k} {v['loads_cpu_s']:.2f} s {v['codes']}" for k, v in m["params"].items()))
    for k, v in m["refusals"].items():
        print(f"check {k}: {v['check_wall_s']:.2f} s, exit {v['exit']}: {v['last_line']}")
    print(f"load average {m['load_avg_before']} -> {m['load_avg_after']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
