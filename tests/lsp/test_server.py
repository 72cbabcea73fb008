"""The language server driven as an editor drives it: a subprocess over stdio, JSON-RPC with
Content-Length framing (tests/lsp/lsp_client.py). The server runs with numpy, mujoco and
matplotlib made unimportable (`GUARDED`): the check path must not need them."""
from __future__ import annotations

import subprocess
import sys

import pytest

pytest.importorskip("pygls")

from conftest import ROOT, TASKS
from lsp_client import Client, ServerError

from primdsl import api

TOWEL = (TASKS / "towel_picking.prim").read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    c = Client(cwd=ROOT)
    caps = c.initialize(ROOT)["capabilities"]
    c.caps = caps
    c.dir = tmp_path_factory.mktemp("lsp")
    yield c
    assert not c.errors_logged(), c.errors_logged()
    assert c.close() == 0


def _open(server, name: str, text: str):
    path = server.dir / name
    path.write_text(text, encoding="utf-8")
    diags = server.open(path, text)
    return path.resolve().as_uri(), diags["diagnostics"]


def _pos(text: str, needle: str, delta: int = 0, nth: int = 0) -> dict:
    """The LSP position of the nth occurrence of `needle` (plus `delta` characters)."""
    k = -1
    for _ in range(nth + 1):
        k = text.index(needle, k + 1)
    k += delta
    line = text.count("\n", 0, k)
    return {"line": line, "character": k - (text.rfind("\n", 0, k) + 1)}


def _at(uri: str, pos: dict) -> dict:
    return {"textDocument": {"uri": uri}, "position": pos}


def _apply(text: str, edits: list[dict]) -> str:
    lines = text.split("\n")
    starts = [0]
    for ln in lines:
        starts.append(starts[-1] + len(ln) + 1)

    def off(p):
        return starts[p["line"]] + p["character"]

    for e in sorted(edits, key=lambda e: off(e["range"]["start"]), reverse=True):
        text = text[: off(e["range"]["start"])] + e["newText"] + text[off(e["range"]["end"]):]
    return text


def test_initialize_announces_every_feature(server):
    caps = server.caps
    for key in ("hoverProvider", "completionProvider", "definitionProvider", "referencesProvider", "renameProvider",
                "documentFormattingProvider", "documentSymbolProvider", "semanticTokensProvider", "codeActionProvider"):
        assert caps.get(key), key
    assert caps["textDocumentSync"]["change"] == 2  # incremental
    assert "keyword" in caps["semanticTokensProvider"]["legend"]["tokenTypes"]


def test_diagnostics_are_those_of_check(server):
    text = TOWEL.replace("Press1(f1), Support2(env)/Search3(f2)", "Press1(f1)/Search3(f1)").replace(
        "param f_ref = 0.5 N", "param f_ref = 0.5")
    uri, diags = _open(server, "bad.prim", text)
    path = str(server.dir / "bad.prim")
    expected = api.loads(text, path).diagnostics
    assert expected and len(diags) == len(expected)
    for got, want in zip(diags, expected):
        assert got["code"] == want.code and got["message"] == want.message and got["source"] == "primdsl"
        assert got["range"]["start"] == {"line": want.span.line - 1, "character": want.span.col - 1}
        assert got["range"]["end"] == {"line": want.span.end_line - 1, "character": want.span.end_col - 1}
        assert got["severity"] == (1 if want.is_error else 2)
    i001 = next(d for d in diags if d["code"] == "I001")
    related = [r["message"] for r in i001["relatedInformation"]]
    assert "'f1' is already in this group" in related and any(r.startswith("help: join the two") for r in related)


def test_a_change_publishes_new_diagnostics_and_quick_fixes(server):
    uri, diags = _open(server, "towel.prim", TOWEL)
    assert diags == []
    broken = TOWEL.replace("    Grasp12(f1, env)/Search3(f2)", "    Grasp12(f1, env)/Serch3(f2)")
    got = server.change(uri, 2, broken)["diagnostics"]
    assert [(d["code"], d["message"]) for d in got] == [("N001", "unknown primitive 'Serch'; did you mean 'Search'?")]
    start = _pos(broken, "Serch3")
    assert got[0]["range"]["start"] == start
    acts = server.request("textDocument/codeAction", {"textDocument": {"uri": uri}, "range": got[0]["range"],
                                                     "context": {"diagnostics": got}})
    fix = next(a for a in acts if a["title"] == "change 'Serch' to 'Search'")
    fixed = _apply(broken, fix["edit"]["changes"][uri])
    assert fixed == TOWEL
    # an incremental change: put it back by the range the fix names
    assert server.change(uri, 3, "Search", rng=fix["edit"]["changes"][uri][0]["range"])["diagnostics"] == []


def test_quick_fixes_for_a_missing_unit_and_a_join(server):
    text = TOWEL.replace("param f_touch = 0.25 N", "param f_touch = 0.25").replace(
        "Press1(f1), Support2(env)/Search3(f2)", "Press1(f1)/Search3(f1)")
    uri, diags = _open(server, "fixes.prim", text)
    titles = {}
    for d in diags:
        for a in server.request("textDocument/codeAction", {"textDocument": {"uri": uri}, "range": d["range"],
                                                           "context": {"diagnostics": [d]}}):
            titles[a["title"]] = a["edit"]["changes"][uri]
    assert "write f_touch in N" in titles and "join the two groups with ','" in titles
    after = _apply(_apply(text, titles["join the two groups with ','"]), titles["write f_touch in N"])
    assert "param f_touch = 0.25 N" in after and "Press1(f1), Search3(f1)" in after
    assert not [d for d in api.loads(after).diagnostics if d.code in ("I001", "U003")]
    text = TOWEL.replace("stroke = 60 mm", "stroke = 60")
    uri, diags = _open(server, "fixes2.prim", text)
    (d,) = [d for d in diags if d["code"] == "U003"]
    (a,) = server.request("textDocument/codeAction", {"textDocument": {"uri": uri}, "range": d["range"],
                                                     "context": {"diagnostics": [d]}})
    assert a["title"] == "write it in mm" and _apply(text, a["edit"]["changes"][uri]) == TOWEL
    text = TOWEL.replace("    Grasp12(f1, f2)/Support2(env)", "    grasp12(f1, f2)/Support2(env)")
    uri, diags = _open(server, "fixes3.prim", text)
    (d,) = [d for d in diags if d["code"] == "P005"]
    (a,) = server.request("textDocument/codeAction", {"textDocument": {"uri": uri}, "range": d["range"],
                                                     "context": {"diagnostics": [d]}})
    assert a["title"] == "write Grasp12" and _apply(text, a["edit"]["changes"][uri]) == TOWEL


def _utf16(s: str) -> int:
    return len(s.encode("utf-16-le")) // 2


def test_positions_are_utf16_columns(server):
    text = 'task t "a towel \U0001F9FA and a caf\u00e9"\nfinger f1\nface 1 "\u00e9\U0001F9FA" normal (0, 0, 1)\n' \
           'state A "\U0001F9FA\U0001F9FA" { Serch1(f1) }\n'
    uri, diags = _open(server, "wide.prim", text)
    (d,) = [d for d in diags if d["code"] == "N001"]
    line = text.split("\n")[3]
    col = line.index("Serch1")
    assert d["range"]["start"] == {"line": 3, "character": _utf16(line[:col])} and _utf16(line[:col]) == col + 2
    assert d["range"]["end"]["character"] == _utf16(line[:col]) + len("Serch1(f1)")
    # a position the client counts in UTF-16 comes back as the same name: hover on f1 in the action
    k = _utf16(line[: line.index("f1)")])
    h = server.request("textDocument/hover", _at(uri, {"line": 3, "character": k}))
    assert h["contents"]["value"].startswith("**finger f1**") and h["range"]["start"]["character"] == k
    face = server.request("textDocument/hover", _at(uri, {"line": 3, "character": _utf16(line[:col]) + 5}))
    assert "normal `(0, 0, 1)`" in face["contents"]["value"]


def test_hover(server):
    uri, _ = _open(server, "hover.prim", TOWEL)

    def hover(needle, delta=0, nth=0):
        r = server.request("textDocument/hover", _at(uri, _pos(TOWEL, needle, delta, nth)))
        return r["contents"]["value"] if r else None

    prim = hover("Search3(f2)", 1)
    assert "built-in primitive" in prim and "needs force information (a force sensor) | yes" in prim
    assert "| `stroke` | 40 mm |" in prim and "| `stiffness` | (0.02, 0.2, 0.2) N/mm |" in prim
    line_of = lambda needle: TOWEL[:TOWEL.index(needle)].count("\n") + 1  # noqa: E731
    assert f"- `set Search3` in state C (line {line_of('    set Search3')}): `stiffness = k_search`" in prim
    assert "`stroke = 60 mm`" in prim
    param = hover("f_ref =")
    assert "**param f_ref** = `0.5 N`" in param and "reference force of the impedance control" in param
    assert f"used 1 time: line {line_of('force = f_ref')} (state C)" in param
    face = hover("Search3(f2)", 6)  # the digit 3 of Search3: face 3
    assert "back side of the towel stack" in face and "normal `(-1, 0, 0)`" in face
    finger = hover('finger f2', 7)
    assert "strokes the back side" in finger and "Table I: C: Search3; D: Insert2" in finger
    state = hover("state C", 6)
    assert "Table I row: f1: Press1 | f2: Search3" in state and "constraint state B" in state
    setting = hover("stroke = 60 mm")
    assert "stroke length" in setting and "default: 40 mm" in setting
    assert "a length" in hover("stroke = 60 mm", 12)
    assert "the subsidiary action between two action states" in hover("transition B -> C")
    assert hover("Search3.gap", 8) == "**Search3.gap**: a length, a result of Search"
    assert hover("Search3.found", 8) == "**Search3.found**: a condition (true or false), a result of Search"
    assert hover("position(f2).x", 13) == "**.x**: its x component"
    assert hover("# Picking", 3) is None


def test_completion(server):
    text = TOWEL.replace("        end_distance = 10 mm\n", "        end_distance = 10 mm\n        \n", 1)
    uri, _ = _open(server, "complete.prim", text)

    def labels(pos):
        r = server.request("textDocument/completion", _at(uri, pos))
        items = r["items"] if isinstance(r, dict) else r
        return {i["label"]: i for i in items}

    in_set = labels(_pos(text, "end_distance = 10 mm\n", len("end_distance = 10 mm\n        ")))
    assert {"stroke", "prominence", "min_rise", "direction"} <= set(in_set) and "depth" not in in_set
    assert in_set["stroke"]["detail"] == "= 40 mm"
    in_state = labels(_pos(text, "    when not Search3.found", 4))
    assert {"Press1", "Grasp12", "Search3", "step", "when", "timeout"} <= set(in_state)
    assert in_state["Press1"]["insertText"] == "Press1($1)" and in_state["Press1"]["insertTextFormat"] == 2
    assert set(labels(_pos(text, "move f2 to (x3", 5))) == {"f1", "f2", "hand"}
    targets = set(labels(_pos(text, "-> gap_missed", 3)))
    assert {"gap_missed", "touch_failed", "A", "F"} <= targets
    assert {"mm", "N", "s", "mm/s"} <= set(labels(_pos(text, "stroke = 60 mm", 12)))
    top = set(labels(_pos(text, "task towel_picking")))
    assert {"param", "state", "transition", "failure", "import"} <= top
    assert {"gap", "found"} <= set(labels(_pos(text, "Search3.found", 8)))
    expr = set(labels(_pos(text, "x3 - r2", 5)))
    assert {"r2", "x0", "f_grasp", "position", "force", "elapsed"} <= expr


def test_definition_and_references(server):
    uri, _ = _open(server, "nav.prim", TOWEL)
    d = server.request("textDocument/definition", _at(uri, _pos(TOWEL, "x3 - r2", 6)))
    assert d == [{"uri": uri, "range": {"start": _pos(TOWEL, "param r2", 6), "end": _pos(TOWEL, "param r2", 8)}}]
    d = server.request("textDocument/definition", _at(uri, _pos(TOWEL, "-> gap_missed", 4)))
    assert d[0]["range"]["start"] == _pos(TOWEL, "failure gap_missed", 8)
    d = server.request("textDocument/definition", _at(uri, _pos(TOWEL, "Press1(f1)", 7)))
    assert d[0]["range"]["start"] == _pos(TOWEL, "finger f1", 7)
    d = server.request("textDocument/definition", _at(uri, _pos(TOWEL, "then probe", 6)))
    assert d[0]["range"]["start"] == _pos(TOWEL, "step probe", 5)
    refs = server.request("textDocument/references", {**_at(uri, _pos(TOWEL, "param r2", 6)),
                                                      "context": {"includeDeclaration": True}})
    code_lines = {i for i, ln in enumerate(TOWEL.split("\n")) if "r2" in ln and not ln.lstrip().startswith("#")}
    assert len(refs) == len(code_lines) == 6 and {r["range"]["start"]["line"] for r in refs} == code_lines
    refs = server.request("textDocument/references", {**_at(uri, _pos(TOWEL, "state C", 6)),
                                                      "context": {"includeDeclaration": False}})
    assert len(refs) == 2  # transition B -> C, transition C -> D
    faces = server.request("textDocument/references", {**_at(uri, _pos(TOWEL, "face 3", 5)),
                                                       "context": {"includeDeclaration": False}})
    assert {TOWEL.split("\n")[r["range"]["start"]["line"]][r["range"]["start"]["character"]] for r in faces} == {"3"}
    assert len(faces) == 7  # Search3 twice, set Search3, Search3.gap/.found, touch f2 on 3, force(f2, 3)


MICHELMAN = '''import "michelman"
task roll "roll a peg between two fingers"
finger f1
finger f2
face 1 normal (0, 1, 0)
face 2 normal (0, -1, 0)

state grasp "hold the peg" {
    Grasp12(f1, f2)
}

transition grasp -> rolled

state rolled "roll it" {
    Roll12(f1, f2)
    set Roll12 {
        radius = 5 mm
    }
}
'''


def test_definition_of_an_imported_primitive_is_in_the_library(server):
    uri, diags = _open(server, "roll.prim", MICHELMAN)
    assert [d for d in diags if d["severity"] == 1] == []
    d = server.request("textDocument/definition", _at(uri, _pos(MICHELMAN, "Roll12(f1", 1)))
    lib = ROOT / "primdsl" / "stdlib" / "michelman.prim"
    assert d[0]["uri"] == lib.resolve().as_uri()
    lib_text = lib.read_text(encoding="utf-8")
    assert d[0]["range"]["start"] == _pos(lib_text, "primitive Roll", 10)
    h = server.request("textDocument/hover", _at(uri, _pos(MICHELMAN, "Roll12(f1", 1)))["contents"]["value"]
    assert "declared in michelman.prim" in h and "| `radius` |" in h


def test_rename(server):
    uri, _ = _open(server, "rename.prim", TOWEL)
    edit = server.request("textDocument/rename", {**_at(uri, _pos(TOWEL, "f_grasp * 0.8", 2)), "newName": "f_hold"})
    after = _apply(TOWEL, edit["changes"][uri])
    assert "f_grasp" not in after and after.count("f_hold") == TOWEL.count("f_grasp")
    assert api.loads(after).ok
    edit = server.request("textDocument/rename", {**_at(uri, _pos(TOWEL, "state C", 6)), "newName": "search"})
    after = _apply(TOWEL, edit["changes"][uri])
    assert "state search " in after and "transition B -> search" in after and "transition search -> D" in after
    assert api.loads(after).ok
    with pytest.raises(ServerError, match="already the name of state D"):
        server.request("textDocument/rename", {**_at(uri, _pos(TOWEL, "state C", 6)), "newName": "D"})
    with pytest.raises(ServerError, match="not a name"):
        server.request("textDocument/rename", {**_at(uri, _pos(TOWEL, "state C", 6)), "newName": "state"})
    assert server.request("textDocument/prepareRename", _at(uri, _pos(TOWEL, "Search3(f2)", 1))) is None


def test_formatting_is_fmt(server, tmp_path):
    messy = TOWEL.replace("    Grasp12(f1, env)/Search3(f2)", "  Grasp12( f1,env )/Search3(f2)").replace(
        "param lift = 150 mm", "param   lift=150 mm")
    uri, _ = _open(server, "messy.prim", messy)
    edits = server.request("textDocument/formatting", {"textDocument": {"uri": uri},
                                                      "options": {"tabSize": 4, "insertSpaces": True}})
    p = tmp_path / "messy.prim"
    p.write_text(messy, encoding="utf-8")
    assert api.format_file(p).changed
    assert _apply(messy, edits) == p.read_text(encoding="utf-8")
    uri, _ = _open(server, "clean.prim", p.read_text(encoding="utf-8"))
    assert server.request("textDocument/formatting", {"textDocument": {"uri": uri},
                                                     "options": {"tabSize": 4, "insertSpaces": True}}) == []
    uri, _ = _open(server, "broken.prim", TOWEL + "\nstate {\n")
    assert server.request("textDocument/formatting", {"textDocument": {"uri": uri},
                                                     "options": {"tabSize": 4, "insertSpaces": True}}) is None
    said = server.wait_for("window/showMessage")["params"]
    assert said["message"] == "not formatted: it does not parse" and said["type"] == 2


def test_document_symbols(server):
    uri, _ = _open(server, "symbols.prim", TOWEL)
    syms = server.request("textDocument/documentSymbol", {"textDocument": {"uri": uri}})
    names = [s["name"] for s in syms]
    for n in ("A", "B", "C", "D", "E", "F", "A -> B", "E -> F", "f_ref", "lift", "gap_missed", "f1", "3"):
        assert n in names, n
    a = syms[names.index("A")]
    assert [c["name"] for c in a["children"]] == ["approach", "preshape", "probe", "climb", "found_x", "over_top", "find_z"]
    assert a["selectionRange"]["start"] == _pos(TOWEL, "state A", 6)
    lines = [s["range"]["start"]["line"] for s in syms]
    assert lines == sorted(lines)


def test_highlights_and_folding(server):
    uri, _ = _open(server, "fold.prim", TOWEL)
    hl = server.request("textDocument/documentHighlight", _at(uri, _pos(TOWEL, "sense x3", 7)))
    assert [h["kind"] for h in hl] == [3, 2]  # written at `sense x3`, read in C -> D
    folds = server.request("textDocument/foldingRange", {"textDocument": {"uri": uri}})
    lines = TOWEL.split("\n")
    state_c = _pos(TOWEL, "state C")["line"]
    close_c = next(i for i, x in enumerate(lines) if x == "}" and i > state_c)
    assert {"startLine": state_c, "endLine": close_c - 1, "kind": "region"} in folds
    assert {"startLine": 0, "endLine": 7, "kind": "comment"} in folds  # the file's opening comment


def _decode(data: list[int], legend: list[str]) -> list[tuple[int, int, int, str]]:
    out, line, col = [], 0, 0
    for i in range(0, len(data), 5):
        dl, dc, n, t, _ = data[i:i + 5]
        line += dl
        col = col + dc if dl == 0 else dc
        out.append((line, col, n, legend[t]))
    return out


def test_semantic_tokens(server):
    uri, _ = _open(server, "tokens.prim", TOWEL)
    data = server.request("textDocument/semanticTokens/full", {"textDocument": {"uri": uri}})["data"]
    legend = server.caps["semanticTokensProvider"]["legend"]["tokenTypes"]
    toks = _decode(data, legend)
    lines = TOWEL.split("\n")
    by = {(lines[ln][c:c + n], ln): t for ln, c, n, t in toks}
    ln = _pos(TOWEL, "state C")["line"]
    assert by[("state", ln)] == "keyword" and by[("C", ln)] == "class"
    ln = _pos(TOWEL, "Grasp12(f1, env)/Search3")["line"]
    assert by[("Grasp", ln)] == "function" and by[("1", ln)] == "enumMember" and by[("f1", ln)] == "parameter"
    ln = _pos(TOWEL, "force = f_ref")["line"]
    assert by[("force", ln)] == "property" and by[("f_ref", ln)] == "variable"
    assert by[("0.5", _pos(TOWEL, "f_ref = 0.5")["line"])] == "number"
    assert by[("N", _pos(TOWEL, "f_ref = 0.5 N")["line"])] == "type"
    assert sum(1 for *_, t in toks if t == "comment") == sum(1 for x in lines if x.lstrip().startswith("#"))


def test_fuzz_inputs_through_did_change_never_crash_the_server(server):
    import importlib.util

    spec = importlib.util.spec_from_file_location("fuzz_inputs", ROOT / "bench" / "fuzz_inputs.py")
    F = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("fuzz_inputs", F)
    spec.loader.exec_module(F)  # type: ignore[union-attr]
    corpus = F.Corpus.load()
    uri, _ = _open(server, "fuzz.prim", TOWEL)
    import random

    rng = random.Random(19)
    for version in range(2, 27):
        _, text = F.input_of(19, version, corpus)
        server.change(uri, version, text)
        k = rng.randrange(len(text) + 1)
        pos = {"line": text.count("\n", 0, k), "character": k - (text.rfind("\n", 0, k) + 1)}
        server.request("textDocument/hover", _at(uri, pos))
        server.request("textDocument/completion", _at(uri, pos))
        server.request("textDocument/definition", _at(uri, pos))
        server.request("textDocument/documentHighlight", _at(uri, pos))
        if version % 4 == 0:
            server.request("textDocument/foldingRange", {"textDocument": {"uri": uri}})
            server.request("textDocument/documentSymbol", {"textDocument": {"uri": uri}})
            server.request("textDocument/semanticTokens/full", {"textDocument": {"uri": uri}})
            server.request("textDocument/formatting", {"textDocument": {"uri": uri}, "options": {"tabSize": 4,
                                                                                             "insertSpaces": True}})
    # half-typed: the towel task typed out line by line
    lines = TOWEL.split("\n")
    for version, n in enumerate(range(0, len(lines), 15), 100):
        text = "\n".join(lines[:n]) + "\n" + lines[n][: len(lines[n]) // 2] if n < len(lines) else TOWEL
        server.change(uri, version, text)
        server.request("textDocument/semanticTokens/full", {"textDocument": {"uri": uri}})
    assert server.errors_logged() == []
    assert server.proc.poll() is None


def test_the_cli_command_serves_and_exits_cleanly():
    c = Client([sys.executable, "-m", "primdsl", "lsp", "--stdio"], cwd=ROOT)
    try:
        c.initialize(ROOT)
        assert c.open(TASKS / "lighter.prim")["diagnostics"] == []
    finally:
        assert c.close() == 0


def test_without_pygls_a_one_line_hint_and_exit_2():
    code = "import sys; sys.modules['pygls'] = None; from primdsl.cli import main; sys.exit(main(['lsp']))"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=30)
    assert r.returncode == 2
    assert r.stderr.strip() == "primdsl lsp: the language server needs pygls: pip install 'primdsl[lsp]'"


def test_a_changed_library_is_checked_again(server):
    lib = server.dir / "mylib.prim"
    lib.write_text('primitive Flick "flick a switch" {\n    force = false\n    dof = 1\n    motion = line\n'
                   '    lowers = hold\n}\n', encoding="utf-8")
    text = ('import "mylib.prim"\ntask t\nfinger f1\nface 1 normal (0, 0, 1)\n\n'
            'state A "flick" {\n    Flick1(f1)\n}\n')
    uri, diags = _open(server, "uses_lib.prim", text)
    assert [d for d in diags if d["severity"] == 1] == []
    lib.write_text(lib.read_text(encoding="utf-8").replace("Flick", "Flip"), encoding="utf-8")
    server.notify("workspace/didChangeWatchedFiles", {"changes": [{"uri": lib.resolve().as_uri(), "type": 2}]})
    got = server.wait_for("textDocument/publishDiagnostics", lambda p: p["uri"] == uri)["params"]["diagnostics"]
    assert [d["code"] for d in got if d["severity"] == 1] == ["N001"]


def test_an_error_in_an_imported_file_is_shown_at_the_import(server):
    lib = server.dir / "badlib.prim"
    lib.write_text('primitive Flick "flick" {\n    lowers = hold\n}\n\nstate S {\n    Flick1(f1)\n}\n', encoding="utf-8")
    text = 'import "badlib.prim"\ntask t\nfinger f1\nface 1 normal (0, 0, 1)\n\nstate A "flick" {\n    Flick1(f1)\n}\n'
    uri, diags = _open(server, "imports_bad.prim", text)
    (d,) = [d for d in diags if d["code"] == "L003"]
    assert d["range"]["start"] == {"line": 0, "character": 0}
    (rel,) = [r for r in d["relatedInformation"] if r["location"]["uri"] == lib.resolve().as_uri()]
    assert rel["location"]["range"]["start"]["line"] == 4 and rel["message"] == d["message"]
