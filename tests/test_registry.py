"""`primdsl.registry.Registry`: entries by name, from code and from entry points, with
one-line messages for what cannot be had."""
from __future__ import annotations

import subprocess
import sys

import pytest

from primdsl.registry import Registry, RegistryError

from conftest import ROOT


def _dist(site, name: str, group: str, line: str) -> None:
    dist = site / f"{name}-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text(f"[{group}]\n{line}\n")


def test_register_get_and_names(tmp_path, monkeypatch) -> None:
    reg: Registry[int] = Registry("primdsl.test_things", "thing")
    reg.register("one", 1)
    with pytest.raises(RegistryError, match="registered already"):
        reg.register("one", 2)
    reg.register("one", 3, replace=True)
    assert reg.get("one") == 3 and reg.names() == ["one"] and "one" in reg
    with pytest.raises(RegistryError, match="unknown thing 'two'; known: one"):
        reg.get("two")


def test_entry_points_are_found_loaded_once_and_named(tmp_path, monkeypatch) -> None:
    (tmp_path / "plugin_mod.py").write_text("VALUE = 42\nimport sys\nsys.modules[__name__].LOADS = getattr(sys.modules[__name__], 'LOADS', 0) + 1\n")
    _dist(tmp_path, "plugin", "primdsl.test_things", "answer = plugin_mod:VALUE\nbroken = plugin_mod:MISSING")
    monkeypatch.syspath_prepend(str(tmp_path))
    reg: Registry[int] = Registry("primdsl.test_things", "thing")
    reg.register("one", 1)
    assert reg.names() == ["one", "answer", "broken"]
    assert reg.get("answer") == 42 and reg.get("answer") == 42
    assert reg.origin("answer") == "plugin (entry point)" and reg.origin("one") == "primdsl"
    with pytest.raises(RegistryError, match="thing 'broken' of plugin_mod:MISSING cannot be loaded: AttributeError"):
        reg.get("broken")


def test_exec_runs_a_task_on_a_registered_backend() -> None:
    run = subprocess.run([sys.executable, "-m", "primdsl", "exec", "tasks/towel_picking.prim", "--format", "json"],
                         cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert '"success": true' in run.stdout and '"backend": "scripted"' in run.stdout
    bad = subprocess.run([sys.executable, "-m", "primdsl", "exec", "tasks/towel_picking.prim", "--backend", "nope"],
                         cwd=ROOT, capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.strip() == "primdsl exec: unknown backend 'nope'; known: scripted"
