"""Packaging: the wheel holds the grammar, the libraries and the profiles, and works alone.

The wheel test builds the wheel, installs it in a fresh virtual environment (with only
the check path's dependencies) and checks, reports and dry-runs the seed tasks from a
directory outside the checkout, so a packaging slip fails CI.
"""
from __future__ import annotations

import re
import subprocess
import sys
import tomllib
import venv
from pathlib import Path

import pytest

from conftest import ROOT, TASKS


def test_the_package_list_matches_the_tree():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "primdsl").rglob("__init__.py")}
    found |= {"primdsl.grammar", "primdsl.hand_profiles"}
    assert listed == found, f"pyproject.toml packages differ from the tree: {sorted(listed ^ found)}"


@pytest.mark.slow
def test_wheel_in_a_fresh_venv(tmp_path):
    wheels = tmp_path / "wheels"
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels), str(ROOT)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    (wheel,) = wheels.glob("primdsl-*.whl")
    import zipfile

    names = zipfile.ZipFile(wheel).namelist()
    for needed in ("primdsl/grammar/primdsl.lark", "primdsl/stdlib/michelman.prim", "primdsl/hand_profiles/fig6_minimal.toml",
                   "primdsl/hand_profiles/models/wonik_allegro/right_hand.xml",
                   "primdsl/hand_profiles/models/wonik_allegro/LICENSE",
                   "primdsl/hand_profiles/models/wonik_allegro/assets/base_link.stl",
                   "primdsl/hand_profiles/models/shadow_hand/right_hand.xml",
                   "primdsl/hand_profiles/models/shadow_hand/LICENSE",
                   "primdsl/sim/scenes/data/box_pinch_lift.toml"):
        assert needed in names, f"{needed} is not in the wheel"
    env = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env)
    py = env / "bin" / "python"
    r = subprocess.run([str(py), "-m", "pip", "install", "-q", "--no-deps", str(wheel)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([str(py), "-m", "pip", "install", "-q", "lark>=1.1.9", "pydantic>=2.6"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    work = tmp_path / "elsewhere"
    work.mkdir()
    primdsl = env / "bin" / "primdsl"
    towel, cap = TASKS / "towel_picking.prim", TASKS / "childproof_cap.prim"
    for args in (["check", str(towel), str(cap)], ["report", str(towel), "--hand", "fig6_minimal"], ["dryrun", str(cap)],
                 ["scene", "list"]):
        r = subprocess.run([str(primdsl), *args], cwd=work, capture_output=True, text=True)
        assert r.returncode == 0, (args, r.stdout, r.stderr)
    assert re.search(r"^box_pinch_lift +primdsl \(data: box_pinch_lift.toml\)$", r.stdout, re.M)  # shipped scene files
    r = subprocess.run([str(py), "-c", "import primdsl.syntax as s, pathlib; print(s.__file__)"], cwd=work, capture_output=True, text=True)
    assert str(ROOT) not in r.stdout, "the fresh venv imported the checkout, not the wheel"
