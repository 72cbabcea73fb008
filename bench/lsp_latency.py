"""How soon the language server publishes diagnostics after a change, on the towel task.

    python bench/lsp_latency.py [--edits 60] [--file tasks/towel_picking.prim] [--format text|json]
                                [--out bench/lsp_results.json]

Starts `primdsl lsp` as an editor does (a subprocess over stdio, tests/lsp/lsp_client.py,
with numpy, mujoco and matplotlib made unimportable: the check path's imports only),
opens the file and sends `--edits` incremental `didChange`s, alternately changing a
parameter's value and typing an error into a state (`Search3` -> `Serch3` and back);
the latency of an edit is the time from writing its `didChange` to reading the
`publishDiagnostics` of its version. Also measured, in the same run: a hover right after
a change (it builds the symbol index), a completion, the semantic tokens, and, after each edit, `primdsl.loads` of the same text
in this process (what the server's check costs without the protocol: the ratio).
Target: a median under 100 ms for the diagnostics.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for _p in (ROOT, ROOT / "tests" / "lsp"):
    if str(_p) not in sys.path:
        sys.path.insert(0, str(_p))

from lsp_client import Client  # noqa: E402

TARGET_MS = 100.0


def _q(xs: list[float]) -> dict:
    xs = sorted(xs)
    return {"median_ms": round(statistics.median(xs), 1), "p90_ms": round(xs[int(0.9 * (len(xs) - 1))], 1),
            "max_ms": round(xs[-1], 1), "n": len(xs)}


def run(path: Path, edits: int) -> dict:
    from primdsl import api

    text = path.read_text(encoding="utf-8")
    api.loads(text, str(path))  # warm: the parser's tables
    c = Client(cwd=ROOT)
    try:
        t0 = time.perf_counter()
        c.initialize(ROOT)
        c.open(path, text)
        started = (time.perf_counter() - t0) * 1000
        uri = path.resolve().as_uri()
        lines = text.split("\n")
        k_param = next(i for i, ln in enumerate(lines) if ln.startswith("param f_ref = 0.5 N"))
        k_state = next(i for i, ln in enumerate(lines) if ln.strip() == "Grasp12(f1, env)/Search3(f2)")
        col = lines[k_state].index("Search3")
        diag_ms, errors_seen, hover_ms, completion_ms, tokens_ms = [], 0, [], [], []
        clean_local: list[float] = []
        dirty_local: list[float] = []
        clean_ms: list[float] = []  # the file checks clean: every pass and the lowering's checks run
        dirty_ms: list[float] = []  # an unknown primitive: the lowering's checks are skipped
        broken = False
        for v in range(2, edits + 2):
            if v % 2:  # the parameter's value: 0.5 -> 0.6 -> 0.5 ...
                new = "0.6" if v % 4 == 1 else "0.5"
                rng = {"start": {"line": k_param, "character": 14}, "end": {"line": k_param, "character": 17}}
            else:  # type an error into state C, then mend it
                broken = not broken
                rng = {"start": {"line": k_state, "character": col}, "end": {"line": k_state, "character": col + 7}}
                new = "Serch3" if broken else "Search3"
                if not broken:
                    rng["end"]["character"] = col + 6
            t = c.notify("textDocument/didChange", {"textDocument": {"uri": uri, "version": v},
                                                    "contentChanges": [{"range": rng, "text": new}]})
            msg = c.wait_for("textDocument/publishDiagnostics", lambda p: p.get("version") == v)
            diag_ms.append((msg["_received"] - t) * 1000)
            errors_seen += bool(msg["params"]["diagnostics"])
            (dirty_ms if msg["params"]["diagnostics"] else clean_ms).append(diag_ms[-1])
            # the same text checked in this process, right after: the ratio is what the protocol costs
            ln = rng["start"]["line"]
            lines[ln] = lines[ln][: rng["start"]["character"]] + new + lines[ln][rng["end"]["character"]:]
            t = time.perf_counter()
            api.loads("\n".join(lines), str(path))
            (dirty_local if msg["params"]["diagnostics"] else clean_local).append((time.perf_counter() - t) * 1000)
            if v % 5 == 0:
                at = {"textDocument": {"uri": uri}, "position": {"line": k_param, "character": 7}}
                t = time.perf_counter()
                c.request("textDocument/hover", at)
                hover_ms.append((time.perf_counter() - t) * 1000)
                t = time.perf_counter()
                c.request("textDocument/completion", {"textDocument": {"uri": uri},
                                                      "position": {"line": k_state + 1, "character": 4}})
                completion_ms.append((time.perf_counter() - t) * 1000)
                t = time.perf_counter()
                c.request("textDocument/semanticTokens/full", {"textDocument": {"uri": uri}})
                tokens_ms.append((time.perf_counter() - t) * 1000)
        logged = c.errors_logged()
    finally:
        c.close()
    d = _q(diag_ms)
    return {
        "file": str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path),
        "startup_to_first_diagnostics_ms": round(started, 1),
        "diagnostics": d, "edits_with_errors": errors_seen,
        "diagnostics_clean": _q(clean_ms), "diagnostics_with_an_error": _q(dirty_ms),
        "hover_after_change": _q(hover_ms), "completion_after_change": _q(completion_ms),
        "semantic_tokens": _q(tokens_ms),
        "loads_in_process_clean": _q(clean_local), "loads_in_process_with_an_error": _q(dirty_local),
        "clean_server_over_in_process": round(statistics.median(clean_ms) / statistics.median(clean_local), 2),
        "target_ms": TARGET_MS, "ok": d["median_ms"] < TARGET_MS and not logged and errors_seen == edits // 2,
        "server_errors": logged,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--edits", type=int, default=60)
    ap.add_argument("--file", default=str(ROOT / "tasks" / "towel_picking.prim"))
    ap.add_argument("--format", choices=("text", "json"), default="text")
    ap.add_argument("--out", default=None, help="also write the JSON here")
    args = ap.parse_args(argv)
    res = run(Path(args.file).resolve(), args.edits)
    if args.out:
        Path(args.out).write_text(json.dumps(res, indent=2) + "\n", encoding="utf-8")
    if args.format == "json":
        print(json.dumps(res, indent=2))
    else:
        d = res["diagnostics"]
        print(f"{res['file']}: diagnostics after a change: median {d['median_ms']} ms, p90 {d['p90_ms']} ms, "
              f"max {d['max_ms']} ms over {d['n']} edits (target < {TARGET_MS:g} ms: {'ok' if res['ok'] else 'MISSED'})")
        print(f"  clean file: median {res['diagnostics_clean']['median_ms']} ms; with an error: median "
              f"{res['diagnostics_with_an_error']['median_ms']} ms")
        print(f"  primdsl.loads of the same texts in this process: clean median {res['loads_in_process_clean']['median_ms']} ms "
              f"(clean file, server / in-process: {res['clean_server_over_in_process']})")
        print(f"  hover after a change: median {res['hover_after_change']['median_ms']} ms; completion: "
              f"{res['completion_after_change']['median_ms']} ms; semantic tokens: "
              f"{res['semantic_tokens']['median_ms']} ms; start to first diagnostics "
              f"{res['startup_to_first_diagnostics_ms']} ms")
        if res["server_errors"]:
            print("  server errors:", *res["server_errors"], sep="\n    ")
    return 0 if res["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
