"""The CLI: exit codes, formats, fmt's safety, and that it says what the API says."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from conftest import ROOT, TASKS
from primdsl import api

SEEDS = sorted(TASKS.glob("*.prim"))


def test_check_clean_tasks_exit_0(cli):
    code, out, _ = cli("check", *map(str, SEEDS))
    assert code == 0 and f"ok: {len(SEEDS)} files checked" in out


def test_check_errors_exit_1_and_print_file_line_col(cli, tmp_path):
    bad = tmp_path / "bad.prim"
    bad.write_text("task t\nfinger f1\nstate A {\n    Serch1(f1)\n}\n")
    code, out, err = cli("check", str(bad))
    assert code == 1
    assert f"{bad}:4:5: error[N001]: unknown primitive 'Serch'; did you mean 'Search'?" in out
    assert "    Serch1(f1)\n   |     ^^^^^^^^^^" in out
    assert "error" in err


def test_usage_errors_exit_2(cli):
    assert cli("check")[0] == 2
    with pytest.raises(SystemExit) as e:
        cli("check", "--format", "yaml", "x.prim")
    assert e.value.code == 2


def test_check_json_is_the_api_diagnostics(cli, tmp_path):
    bad = tmp_path / "bad.prim"
    bad.write_text("task t\nfinger f1\nstate A {\n    Press1(f1)/Search3(f1)\n}\n")
    code, out, _ = cli("check", "--format", "json", str(bad))
    data = json.loads(out)
    assert code == 1 and data["errors"] == len(api.load(bad).errors)
    assert [d["code"] for d in data["files"][0]["diagnostics"]] == [d.code for d in api.load(bad).diagnostics]
    assert all(d["line"] and d["col"] for d in data["files"][0]["diagnostics"])


def test_check_states_on_the_command_line(cli):
    code, out, _ = cli("check", "--state", "C: Press1(f1), Support2(env)/Search3(f2)", "--state", "E: Grasp12(f1, f2)")
    assert code == 0
    code, out, _ = cli("check", "--state", "X: Press1(f1)/Search3(f1)")
    assert code == 1 and "<state 1>:1:15: error[I001]" in out


def test_a_missing_file_is_a_diagnostic_not_a_traceback(cli, tmp_path):
    code, out, err = cli("check", str(tmp_path / "nope.prim"))
    assert code == 1 and "no such file" in out and "Traceback" not in out + err


def test_fmt_check_and_rewrite(cli, tmp_path):
    f = tmp_path / "t.prim"
    f.write_text("task t  # the task\nfinger   f1\n\n\n\nstate A{Press1( f1 )}\n")
    code, out, _ = cli("fmt", "--check", str(f))
    assert code == 1 and "would reformat" in out
    before = f.read_text()
    code, _, _ = cli("fmt", str(f))
    after = f.read_text()
    assert code == 0 and after != before and "# the task" in after
    assert cli("fmt", "--check", str(f))[0] == 0
    assert api.loads(after).task == api.loads(before).task


def test_fmt_leaves_a_file_that_does_not_parse_byte_for_byte(cli, tmp_path):
    f = tmp_path / "broken.prim"
    data = b"task t\nstate A {\n    Press1(f1\n}\n"
    f.write_bytes(data)
    mode = 0o640
    os.chmod(f, mode)
    code, _, err = cli("fmt", str(f))
    assert code == 1 and "not formatted" in err and "error[P011]" in err
    assert f.read_bytes() == data and (f.stat().st_mode & 0o777) == mode
    assert not [p for p in tmp_path.iterdir() if p.name != "broken.prim"]  # no temp files left


def test_fmt_writes_atomically_and_keeps_the_mode(cli, tmp_path):
    f = tmp_path / "t.prim"
    f.write_text("task t\nfinger f1\nstate A { Press1(f1) }\n")
    os.chmod(f, 0o600)
    inode = f.stat().st_ino
    cli("fmt", str(f))
    assert (f.stat().st_mode & 0o777) == 0o600
    assert f.stat().st_ino != inode  # replaced by rename, never rewritten in place
    assert [p.name for p in tmp_path.iterdir()] == ["t.prim"]


@pytest.mark.parametrize("task", [p.stem for p in SEEDS])
def test_seed_tasks_are_formatted(cli, task):
    assert cli("fmt", "--check", str(TASKS / f"{task}.prim"))[0] == 0


@pytest.mark.parametrize("task", [p.stem for p in SEEDS])
def test_compile_outputs_equal_the_api(cli, task):
    doc = api.load(TASKS / f"{task}.prim")
    program, _ = api.compile(doc)
    code, out, _ = cli("compile", str(TASKS / f"{task}.prim"), "--emit", "program", "--format", "json")
    assert code == 0 and out.strip() == api.program_json(program)
    code, out, _ = cli("compile", str(TASKS / f"{task}.prim"), "--emit", "table")
    assert out.strip() == api.program_tables(program)
    code, out, _ = cli("compile", str(TASKS / f"{task}.prim"), "--emit", "ir")
    from primdsl import ir

    assert out.strip() == ir.to_json(doc.task)


@pytest.mark.parametrize("task", ["towel_picking", "childproof_cap"])
def test_report_json_equals_the_api(cli, task):
    from primdsl.analysis import report

    doc = api.load(TASKS / f"{task}.prim")
    code, out, _ = cli("report", str(TASKS / f"{task}.prim"), "--hand", "hand_profiles/fig6_minimal.toml", "--format", "json")
    assert code == 0
    assert json.loads(out) == json.loads(report(doc, [str(ROOT / "hand_profiles" / "fig6_minimal.toml")]).to_json())


def test_dryrun_equals_the_api(cli):
    code, out, _ = cli("dryrun", str(TASKS / "childproof_cap.prim"), "--format", "json")
    run, _ = api.dry_run(api.load(TASKS / "childproof_cap.prim"))
    got = json.loads(out)
    assert code == 0 and got["success"] and got["entered"] == run.entered


def test_schema(cli):
    code, out, _ = cli("schema")
    assert code == 0 and "PrimitiveAction" in json.loads(out)["$defs"]
    code, out, _ = cli("schema", "--of", "program")
    assert code == 0 and "AxisProgram" in json.loads(out)["$defs"]


def test_internal_errors_print_one_line_not_a_traceback(cli, monkeypatch):
    import primdsl.api

    def boom(path):
        raise RuntimeError("synthetic")

    monkeypatch.setattr(primdsl.api, "load", boom)
    code, out, err = cli("check", "x.prim")
    assert code == 3 and "internal error: RuntimeError: synthetic" in err and "Traceback" not in err


def test_check_path_imports_no_heavy_modules():
    code = (
        "import sys; from primdsl.cli import main\n"
        "rc = main(['check', 'tasks/towel_picking.prim', '-q']); main(['fmt', '--check', 'tasks/towel_picking.prim'])\n"
        "main(['report', 'tasks/towel_picking.prim', '--hand', 'hand_profiles/fig6_minimal.toml'])\n"
        "heavy = [m for m in ('mujoco', 'numpy', 'matplotlib') if m in sys.modules]\n"
        "assert not heavy, heavy\n"
    )
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_graph_of_the_program_is_michelmans_state_machine(cli):
    code, out, _ = cli("graph", str(TASKS / "childproof_cap.prim"), "--program", "--format", "dot")
    assert code == 0
    for state in ("grasp", "press_turn", "regrasp", "pull_turn", "test_free", "lift"):
        assert f'"{state}"' in out
    assert "loop_bound_exceeded" in out  # the regrasp loop's bound
    code, svg, _ = cli("graph", str(TASKS / "childproof_cap.prim"), "--program", "--format", "svg")
    assert code == 0 and svg.lstrip().startswith("<svg") and "test_free" in svg
