"""Shared test helpers: paths, golden files, the CLI in-process."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TASKS = ROOT / "tasks"
GOLDEN = ROOT / "tests" / "golden"
SHARED_HANDS = ROOT.parent / "shared" / "hands"
UPDATE = bool(os.environ.get("PRIMDSL_UPDATE_GOLDEN"))

# offscreen OpenGL for the tests of stills and video: chosen before anything imports mujoco
try:
    from primdsl.sim.pictures import RenderError, prepare_gl

    prepare_gl()
except RenderError:  # no EGL or OSMesa here: those tests skip
    pass


def golden(path: Path, actual: str) -> None:
    """Compare `actual` with the golden file at `path` (PRIMDSL_UPDATE_GOLDEN=1 rewrites it)."""
    if UPDATE or not path.exists():
        if not UPDATE:
            pytest.fail(f"missing golden file {path.relative_to(ROOT)}; run with PRIMDSL_UPDATE_GOLDEN=1 and review it")
        path.write_text(actual, encoding="utf-8")
        return
    expected = path.read_text(encoding="utf-8")
    assert actual == expected, f"{path.relative_to(ROOT)} differs (PRIMDSL_UPDATE_GOLDEN=1 rewrites it; review the diff)"


@pytest.fixture
def in_root(monkeypatch):
    monkeypatch.chdir(ROOT)
    return ROOT


@pytest.fixture
def cli(capsys):
    """Run the CLI in-process: returns (exit code, stdout, stderr)."""
    from primdsl.cli import main

    def run(*args: str):
        code = main(list(args))
        out, err = capsys.readouterr()
        return code, out, err

    return run
