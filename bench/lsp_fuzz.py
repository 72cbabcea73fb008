"""The front-end fuzzer's inputs fed to the language server through didChange, with every request.

    python bench/lsp_fuzz.py [--inputs 500] [--seed 0] [--format text|json]

Starts `primdsl lsp` as an editor does (tests/lsp/lsp_client.py, numpy, mujoco and
matplotlib unimportable), opens a file, and replaces its text with input i of
bench/fuzz_inputs.py's mix for i < `--inputs` (generated, token-, line- and
character-mutated task files). After each change it waits for that version's
diagnostics, then sends hover, completion, definition, references, highlights,
prepareRename and code actions at a random position, and every 4th time document symbols,
folding, semantic tokens and formatting. A finding is an error the server logged, an
error answer, or a server that stopped; the short version runs in tests/lsp.
"""
from __future__ import annotations

import argparse
import json
import random
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
for _p in (ROOT, ROOT / "bench", ROOT / "tests" / "lsp"):
    if str(_p) not in sys.path:
        sys.path.insert(0, str(_p))

import fuzz_inputs as F  # noqa: E402
from lsp_client import Client, ServerError  # noqa: E402


def run(n: int, seed: int, workdir: Path) -> dict:
    corpus = F.Corpus.load()
    rng = random.Random(seed)
    path = workdir / "fuzz.prim"
    path.write_text("", encoding="utf-8")
    c = Client(cwd=ROOT)
    findings: list[dict] = []
    slowest = (0.0, -1)
    seen = 0  # errors logged so far
    try:
        c.initialize(ROOT)
        c.open(path, "")
        uri = path.resolve().as_uri()
        for i in range(n):
            _, text = F.input_of(seed, i, corpus)
            t = time.perf_counter()
            c.change(uri, i + 2, text)
            slowest = max(slowest, (time.perf_counter() - t, i))
            k = rng.randrange(len(text) + 1)
            pos = {"line": text.count("\n", 0, k), "character": k - (text.rfind("\n", 0, k) + 1)}
            at = {"textDocument": {"uri": uri}, "position": pos}
            doc = {"textDocument": {"uri": uri}}
            calls = [("textDocument/hover", at), ("textDocument/completion", at), ("textDocument/definition", at),
                     ("textDocument/references", {**at, "context": {"includeDeclaration": True}}),
                     ("textDocument/documentHighlight", at), ("textDocument/prepareRename", at),
                     ("textDocument/codeAction", {**doc, "range": {"start": {"line": 0, "character": 0}, "end": pos},
                                                  "context": {"diagnostics": []}})]
            if i % 4 == 0:
                calls += [("textDocument/documentSymbol", doc), ("textDocument/foldingRange", doc),
                          ("textDocument/semanticTokens/full", doc),
                          ("textDocument/formatting", {**doc, "options": {"tabSize": 4, "insertSpaces": True}})]
            for method, params in calls:
                try:
                    c.request(method, params)
                except ServerError as exc:
                    findings.append({"input": i, "method": method, "error": str(exc)})
            logged = c.errors_logged()
            findings += [{"input": i, "logged": msg} for msg in logged[seen:]]
            seen = len(logged)
        alive = c.proc.poll() is None
    finally:
        code = c.close()
    return {"inputs": n, "seed": seed, "findings": findings, "alive_to_the_end": alive, "exit_code": code,
            "slowest_change_s": round(slowest[0], 3), "slowest_input": slowest[1]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--inputs", type=int, default=500)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--format", choices=("text", "json"), default="text")
    args = ap.parse_args(argv)
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        res = run(args.inputs, args.seed, Path(d))
    if args.format == "json":
        print(json.dumps(res, indent=2))
    else:
        print(f"{res['inputs']} inputs (seed {res['seed']}): {len(res['findings'])} findings; server alive to the end: "
              f"{res['alive_to_the_end']}, exit code {res['exit_code']}; slowest change {res['slowest_change_s']} s "
              f"(input {res['slowest_input']})")
        for f in res["findings"][:10]:
            print("  ", json.dumps(f)[:400])
    return 0 if not res["findings"] and res["alive_to_the_end"] and res["exit_code"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
