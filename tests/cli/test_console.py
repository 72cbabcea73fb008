"""`primdsl.cli.console`, the program: a bounded command runs without the cyclic collector
and ends its process at once, with all of its output and its exit status."""
from __future__ import annotations

import gc
import subprocess
import sys

from primdsl.cli import BOUNDED, main

from conftest import ROOT


def test_main_gives_the_collector_back(capsys) -> None:
    assert "check" in BOUNDED and "run" not in BOUNDED
    assert main(["check", str(ROOT / "tasks" / "towel_picking.prim")]) == 0
    assert gc.isenabled()


def test_a_bounded_command_exits_with_its_output_and_status(tmp_path) -> None:
    bad = tmp_path / "bad.prim"
    bad.write_text("task t\nfinger f1\nstate A { Press1(f9) }\n", encoding="utf-8")
    run = subprocess.run([sys.executable, "-m", "primdsl", "check", str(bad), "tasks/towel_picking.prim"],
                         cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 1
    assert f"{bad}:3:" in run.stdout and run.stdout.endswith("\n")
    assert run.stderr.endswith("in 2 files\n")
    ok = subprocess.run([sys.executable, "-m", "primdsl", "fmt", "--check", "tasks/towel_picking.prim"],
                        cwd=ROOT, capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
