"""editors/vscode holds a valid extension: its manifest names files that exist, the grammar's
includes resolve, and the client starts `primdsl lsp`. (bench/dev/textmate_check.py runs the
grammar itself, through vscode-textmate, against the server's semantic tokens.)"""
from __future__ import annotations

import json
import re

from conftest import ROOT

EXT = ROOT / "editors" / "vscode"


def test_the_manifest_names_files_that_exist():
    pkg = json.loads((EXT / "package.json").read_text(encoding="utf-8"))
    assert (EXT / pkg["main"]).is_file() and pkg["engines"]["vscode"].startswith("^")
    (lang,) = pkg["contributes"]["languages"]
    assert lang["id"] == "prim" and lang["extensions"] == [".prim"]
    assert json.loads((EXT / lang["configuration"]).read_text(encoding="utf-8"))["comments"]["lineComment"] == "#"
    (gram,) = pkg["contributes"]["grammars"]
    grammar = json.loads((EXT / gram["path"]).read_text(encoding="utf-8"))
    assert gram["language"] == "prim" and gram["scopeName"] == grammar["scopeName"] == "source.prim"
    assert pkg["contributes"]["configuration"]["properties"]["primdsl.server.args"]["default"] == ["lsp"]
    assert "vscode-languageclient" in pkg["dependencies"]


def test_the_grammar_includes_resolve_and_its_patterns_compile():
    grammar = json.loads((EXT / "syntaxes" / "prim.tmLanguage.json").read_text(encoding="utf-8"))
    repo = grammar["repository"]
    text = json.dumps(grammar)
    for name in re.findall(r'"include": "#([^"]+)"', text):
        assert name in repo, name
    assert {p["include"][1:] for p in grammar["patterns"]} == set(repo)  # every rule is used

    def walk(node):
        if isinstance(node, dict):
            for key in ("match", "begin", "end"):
                if key in node:
                    re.compile(node[key])  # the grammar's regexes are in the subset Python shares with Oniguruma
            for v in node.values():
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(grammar)


def test_the_client_starts_the_configured_server():
    js = (EXT / "extension.js").read_text(encoding="utf-8")
    assert 'require("vscode-languageclient/node")' in js
    assert 'config.get("server.command", "primdsl")' in js and 'config.get("server.args", ["lsp"])' in js
