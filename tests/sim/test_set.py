"""``--set NAME=VALUE`` on run, compile, dryrun and report: a task parameter's value,
parsed and unit-checked like the file (a library's parameter too), errors located in
the argument (``<--set N>``), every error of the arguments in one run."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from primdsl import api
from primdsl.cli import main

ROOT = Path(__file__).resolve().parents[2]
TASK = ROOT / "tasks" / "childproof_cap.prim"


def _param(doc, name):
    return next(p for p in doc.task.params if p.name == name)


def test_a_value_replaces_the_files():
    doc = api.load(TASK, overrides=["f_grasp=8 N", "turn = 45 deg"])
    assert doc.ok, doc.render()
    assert (_param(doc, "f_grasp").value.value, _param(doc, "f_grasp").value.unit) == (8.0, "N")
    assert _param(doc, "turn").value.value == 45.0
    program, _ = api.compile(doc)
    plain, _ = api.compile(api.load(TASK))
    assert program.params["f_grasp"] == pytest.approx(8.0) and plain.params["f_grasp"] == pytest.approx(6.0)
    assert program.params["turn"] == pytest.approx(plain.params["turn"] / 2)


@pytest.mark.parametrize("arg,code,col,words", [
    ("f_grap=8 N", "N005", 1, "no parameter 'f_grap' to set; did you mean 'f_grasp'?"),
    ("f_grasp=8", "U003", 9, "'f_grasp' is a force (N)"),
    ("f_grasp=8 mm", "U001", 9, "not a length (mm)"),
    ("f_grasp=8 Nx", "U002", 11, "unknown unit 'Nx'"),
    ("f_grasp 8 N", "P001", 9, "unexpected"),
])
def test_errors_are_located_on_the_command_line(arg, code, col, words):
    doc = api.load(TASK, overrides=["eps=2 mm", arg])
    assert not doc.ok
    (d,) = doc.errors
    assert (d.code, d.span.file, d.span.line, d.span.col) == (code, "<--set 2>", 1, col)
    assert words in d.message
    assert doc.render().splitlines()[1:3][0].endswith(arg)  # the argument, then the caret


def test_every_bad_argument_in_one_run():
    doc = api.load(TASK, overrides=["f_grasp=8", "turn=3 mm"])
    assert [d.span.file for d in doc.errors] == ["<--set 1>", "<--set 2>"]


def test_compile_dryrun_report_take_set(capsys):
    assert main(["compile", str(TASK), "--set", "f_grasp=8 N"]) == 0
    assert json.loads(capsys.readouterr().out)["params"]["f_grasp"] == pytest.approx(8.0)
    assert main(["dryrun", str(TASK), "--set", "f_grasp=8 N", "--format", "json"]) == 0
    capsys.readouterr()
    assert main(["report", str(TASK), "--set", "f_grasp=8"]) == 1
    err = capsys.readouterr().err
    assert "<--set 1>:1:9: error[U003]" in err and " 1 | f_grasp=8" in err
    assert main(["report", "--state", "C: Press1(f1)", "--set", "f=1 N"]) == 2
