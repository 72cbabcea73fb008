"""Does the VS Code extension's TextMate grammar colour the task files as the language server does?

    python bench/dev/textmate_check.py [FILE ...]      (default: tasks/*.prim and the shipped library)

Tokenises the files with editors/vscode/syntaxes/prim.tmLanguage.json through
vscode-textmate and vscode-oniguruma (`npm install` in editors/vscode first; this
script runs it when node_modules is missing), as VS Code does, and compares the scope of
every token with the semantic token type the server gives it
(`primdsl.lsp.features.Analysis.semantic_tokens`). A token the grammar leaves with the
file's scope alone (a parameter used in an expression: only the server knows what it
names) is counted as unscoped, not as a disagreement; a token the grammar scopes as
something else is a disagreement, printed. Exit 1 when there is one.
"""
from __future__ import annotations

import json
import subprocess
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
EXT = ROOT / "editors" / "vscode"

#: semantic token type -> the TextMate scopes (prefixes) that agree with it
AGREE = {
    "keyword": ("keyword.other", "keyword.control", "keyword.operator.logical", "constant.language.boolean"),
    "comment": ("comment",),
    "string": ("string",),
    "number": ("constant.numeric",),
    "type": ("keyword.other.unit",),
    "function": ("entity.name.function", "support.function"),
    "class": ("entity.name.type.state", "entity.name.label"),
    "method": ("entity.name.function.step", "entity.name.label"),
    "event": ("entity.name.tag.failure", "entity.name.label"),
    "enumMember": ("constant.other.face", "constant.language.direction", "variable.other.property"),
    "parameter": ("variable.parameter", "variable.language"),
    "variable": ("variable.other.constant", "variable.other.sensed", "variable.language"),
    "property": ("variable.other.property",),
    "namespace": ("entity.name.namespace",),
}


def textmate_tokens(files: list[Path]) -> dict[str, list]:
    if not (EXT / "node_modules" / "vscode-textmate").is_dir():
        subprocess.run(["npm", "install", "--no-audit", "--no-fund"], cwd=EXT, check=True)
    out = subprocess.run(["node", "scripts/tokenize.js", "--json", *map(str, files)], cwd=EXT, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)


def compare(path: Path, tm: list) -> tuple[Counter, list[str]]:
    from primdsl.lsp.features import Analysis

    text = path.read_text(encoding="utf-8")
    a = Analysis(text, str(path))
    lines = text.split("\n")
    starts = [0]
    for ln in lines:
        starts.append(starts[-1] + len(ln) + 1)
    scope_at = {}
    for line, s, e, scopes in tm:
        for k in range(s, e):
            scope_at[starts[line] + k] = scopes[-1]
    counts: Counter = Counter()
    bad = []
    for s, e, typ, _ in a.semantic_tokens():
        scope = scope_at.get(s, "source.prim")
        if scope == "source.prim":
            counts["unscoped"] += 1
        elif scope.startswith(AGREE[typ]):
            counts["agree"] += 1
        else:
            counts["disagree"] += 1
            line, col = a.index.position(s)
            bad.append(f"{path.name}:{line + 1}:{col + 1}: {text[s:e]!r} is {typ} to the server, {scope} to the grammar")
    return counts, bad


def main(argv: list[str]) -> int:
    files = [Path(f).resolve() for f in argv] or sorted((ROOT / "tasks").glob("*.prim")) + sorted(
        (ROOT / "primdsl" / "stdlib").glob("*.prim"))
    tm = textmate_tokens(files)
    total: Counter = Counter()
    all_bad = []
    for f in files:
        counts, bad = compare(f, tm[str(f)])
        total += counts
        all_bad += bad
        print(f"{f.name}: {counts['agree']} agree, {counts['unscoped']} unscoped by the grammar, {counts['disagree']} disagree")
    n = sum(total.values())
    print(f"all: {total['agree']}/{n} semantic tokens scoped alike ({100 * total['agree'] / max(n, 1):.1f} %), "
          f"{total['unscoped']} left to the server, {total['disagree']} disagreements")
    for b in all_bad[:40]:
        print("  " + b)
    return 1 if all_bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
