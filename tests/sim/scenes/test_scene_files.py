"""Scene files: the shipped ones load; a bad one gives every error located (file:line:col,
the line, a caret), from the loader and from `primdsl scene check`, never a traceback.
No MuJoCo here: reading a scene file imports neither mujoco nor numpy."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from primdsl.cli import main
from primdsl.sim.scenes import DATA_DIR
from primdsl.sim.scenes.spec import Q, load_scene_file, scene_from_text

ROOT = Path(__file__).resolve().parents[3]

GOOD = '''name = "box_here"
[palm]
start = "0, 0, 90 mm"
[[finger]]
name = "f1"
start = "0, -40, 15 mm"
[[body]]
name = "table"
shape = "box"
size = "400, 400, 40 mm"
pos = "0, 0, -20 mm"
[[body]]
name = "box"
shape = "box"
size = "30..40, 30, 30 mm"
pos = "0, 0, 15 mm"
free = true
mass = "50 g"
[[face]]
id = 1
body = "box"
side = "-y"
[verdict]
success = "rise(box) > 20 mm for 0.3 s and contact(box, f1)"
'''


def errors(text: str, path: str = "s.toml") -> list[tuple[int, int, str, str]]:
    spec, diags = scene_from_text(text, path)
    assert (spec is None) == bool(diags)
    return [(d.span.line, d.span.col, d.code, d.message) for d in diags]


def test_the_shipped_scene_files_load():
    names = set()
    for p in sorted(DATA_DIR.glob("*.toml")):
        spec, diags = load_scene_file(p)
        assert not diags, [str(d.span) + " " + d.message for d in diags]
        assert spec.success is not None and spec.fingers and spec.faces
        names.add(spec.name)
    assert {"sheet_on_table", "box_pinch_lift", "peg_in_hole"} <= names


def test_values_carry_units_and_ranges():
    spec, diags = scene_from_text(GOOD)
    assert not diags
    box = spec.bodies[1]
    assert box.size[0] == Q(0.03, 0.04) and box.size[1] == Q.of(0.03)  # '30..40, 30, 30 mm': mm applies to all
    assert box.mass == Q.of(0.05) and box.free
    assert spec.faces[0].normal == (0.0, -1.0, 0.0)
    assert spec.fault_bodies == ("box",)  # the free bodies, by default


def test_a_typo_is_located_with_a_suggestion():
    got = errors(GOOD.replace('shape = "box"\nsize = "30..40', 'shap = "box"\nsize = "30..40'))
    assert (14, 1, "C002", "unknown key 'shap'; did you mean 'shape'?") in got
    assert any(code == "C003" and "needs 'shape'" in msg for _, _, code, msg in got)


def test_a_missing_or_wrong_unit_is_located_at_the_value():
    got = errors(GOOD.replace('mass = "50 g"', 'mass = "50"').replace('pos = "0, 0, 15 mm"', 'pos = "0, 0, 15 deg"'))
    assert [(line, col, code) for line, col, code, _ in got] == [(16, 8, "C005"), (18, 9, "C005")]
    assert "is an angle" in got[0][3] and "no unit" in got[1][3]  # 'deg' applies to every item
    assert errors(GOOD.replace('mass = "50 g"', "mass = 50"))[0][2:] == (
        "C005", "'mass' needs a unit: a mass (g) such as \"50 g\"")


def test_a_predicate_naming_a_missing_body_points_into_the_string():
    got = errors(GOOD.replace("contact(box, f1)", "contact(bx, f1)"))
    assert got == [(24, 52, "C006", "'bx' is not a body or finger of this scene; did you mean 'box'?")]
    got = errors(GOOD.replace("rise(box) > 20 mm", "rise(box) > 20 N"))
    assert got[0][2] == "C005" and "a force" in got[0][3]
    assert errors(GOOD.replace("rise(box) > 20 mm", "rise(box) >> 20 mm"))[0][2] == "C008"


def test_every_error_of_a_file_at_once_and_toml_syntax():
    bad = GOOD.replace('side = "-y"', 'side = "y"').replace('mass = "50 g"', 'mass = "50 mm"') \
        .replace('name = "table"', 'name = "table"\ncolour = "red"')
    assert [code for _, _, code, _ in errors(bad)] == ["C002", "C005", "C009"]
    assert errors('name = "x"\n[palm\n')[0][:3] == (2, 6, "C001")


def test_a_missing_mesh_or_mjcf_file(tmp_path):
    text = GOOD.replace('shape = "box"\nsize = "30..40, 30, 30 mm"', 'shape = "mesh"\nmesh = "nowhere.stl"')
    p = tmp_path / "s.toml"
    p.write_text(text + '[[mjcf]]\nfile = "drawer.xml"\n', encoding="utf-8")
    spec, diags = load_scene_file(p)
    assert spec is None
    assert [(d.code, d.span.line) for d in diags] == [("C007", 15), ("C007", 26)]
    assert "nowhere.stl" in diags[0].message


def test_scene_check_prints_located_errors_without_a_traceback(tmp_path, capsys):
    p = tmp_path / "bad.toml"
    p.write_text(GOOD.replace("rise(box)", "rise(lid)"), encoding="utf-8")
    assert main(["scene", "check", str(p)]) == 1
    err = capsys.readouterr().err
    assert f"{p}:24:17: error[C006]: 'lid' is not a body or finger of this scene" in err
    assert "^^^" in err and "Traceback" not in err
    good = tmp_path / "good.toml"
    good.write_text(GOOD, encoding="utf-8")
    assert main(["scene", "check", str(good)]) == 0
    assert "ok:" in capsys.readouterr().out


def test_scene_new_writes_a_template_that_checks(tmp_path, capsys):
    out = tmp_path / "mine.toml"
    assert main(["scene", "new", "mine", "-o", str(out)]) == 0
    spec, diags = load_scene_file(out)
    assert not diags and spec.name == "mine"
    assert main(["scene", "new", "mine", "-o", str(out)]) == 2  # no overwrite without --force
    assert main(["scene", "new", "not a name"]) == 2


def test_reading_scene_files_imports_no_mujoco():
    code = ("import sys; from primdsl.sim.scenes.spec import load_scene_file; from primdsl.sim import scenes; "
            f"s, d = load_scene_file({str(DATA_DIR / 'peg_in_hole.toml')!r}); assert s and not d; scenes.names(); "
            "assert not {'mujoco', 'numpy'} & set(sys.modules), sorted(m for m in sys.modules if 'mujoco' in m)")
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)
