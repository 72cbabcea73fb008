"""Numbers people read are in the task's units and never `-0` (dryrun, compile's tables)."""
from __future__ import annotations

import re
from pathlib import Path

from primdsl import api
from primdsl.lower.printer import number

TASKS = Path(__file__).resolve().parents[2] / "tasks"


def test_number_has_no_negative_zero():
    assert number(-0.0) == "0"
    assert number(-1e-9, 4) == "-1e-09"
    assert number(-0.00004, 1) == "-4e-05"
    assert number(-0.4) == "-0.4"


def test_dryrun_text_in_task_units():
    run, diags = api.dry_run(api.load(TASKS / "towel_picking.prim"))
    text = run.text()
    assert not re.search(r"(?<![\w.])-0(?![.\d])", text), text
    sensed = next(line for line in text.splitlines() if line.startswith("sensed: "))
    # every sensed value of the towel task is a position: in mm, as the task writes them
    for item in sensed[len("sensed: "):].split(", "):
        assert item.endswith(" mm"), item
    z0 = float(re.search(r"z0 = (\S+) mm", sensed).group(1))
    assert 1.0 < abs(z0) < 100.0  # millimetres, not metres


def test_compile_tables_have_no_negative_zero():
    for task in sorted(TASKS.glob("*.prim")):
        prog, _ = api.compile(api.load(task))
        text = api.program_tables(prog) + api.program_text(prog)
        assert not re.search(r"(?<![\w.])-0(?![.\d])", text), task
