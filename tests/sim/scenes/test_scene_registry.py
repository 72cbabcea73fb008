"""One registry: Python scenes, shipped scene files, a user's package through the
``primdsl.scenes`` entry point group; a task names its scene by name or by file (relative
to the task file); a task that does not fit its scene is refused before any trial."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from primdsl import api
from primdsl.cli import main
from primdsl.sim import scenes
from primdsl.sim.run import plan

ROOT = Path(__file__).resolve().parents[3]
TASKS = ROOT / "tasks"
YASKAWA = str(ROOT / "hand_profiles" / "yaskawa_4f.toml")
BOX = scenes.DATA_DIR / "box_pinch_lift.toml"


@pytest.fixture
def fresh_registry(monkeypatch):
    """`scenes.SCENES` as a new process has it (entry points not read yet), for this test."""
    monkeypatch.setattr(scenes, "SCENES", scenes.Registry(scenes.ENTRY_POINT_GROUP, "scene", scenes.SceneEntry,
                                                          adapt=scenes._plugin_entry, builtin=scenes._python_scenes))


def _install_plugin(tmp_path, monkeypatch, dist: str, entry: str) -> None:
    """A distribution `dist` on the path whose ``primdsl.scenes`` group has `entry`
    (``name = module:attr``), as `pip install` of a user's package would leave it."""
    info = tmp_path / f"{dist.replace('-', '_')}-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 1.0\n", encoding="utf-8")
    (info / "entry_points.txt").write_text(f"[primdsl.scenes]\n{entry}\n", encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))


def test_every_kind_of_scene_is_in_one_registry(capsys):
    by_name = dict(scenes.entries())
    assert by_name["towel_stack"].module and by_name["childproof_bottle"].module
    assert by_name["box_pinch_lift"].path and by_name["box_pinch_lift"].origin.startswith("primdsl (data")
    assert scenes.find("BOX_PINCH_LIFT").name == "box_pinch_lift" == scenes.find("box").name  # an alias
    assert main(["scene", "list"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"^towel_stack +primdsl \(Python\)$", out, re.M)
    assert re.search(r"^peg_in_hole +primdsl \(data: peg_in_hole.toml\)$", out, re.M)


def test_a_users_package_adds_a_scene_through_the_entry_point_group(tmp_path, monkeypatch, capsys, fresh_registry):
    (tmp_path / "my_scene.toml").write_text(BOX.read_text(encoding="utf-8").replace(
        'name = "box_pinch_lift"', 'name = "my_box"'), encoding="utf-8")
    (tmp_path / "my_scenes.py").write_text(
        "from pathlib import Path\nSCENE = Path(__file__).with_name('my_scene.toml')\n", encoding="utf-8")
    _install_plugin(tmp_path, monkeypatch, "my-scenes", "my_box = my_scenes:SCENE")
    e = scenes.find("my_box")
    assert e is not None and e.path and e.path.endswith("my_scene.toml")
    assert "entry point my_scenes:SCENE" in e.origin
    assert e.offer.faces is not None and set(e.offer.faces) == {"1", "2", "3"}
    p = plan(TASKS / "pinch_lift.prim", YASKAWA, "my_box")
    assert p.problem is None, p.message
    assert main(["scene", "list"]) == 0
    assert re.search(r"^my_box +entry point my_scenes:SCENE", capsys.readouterr().out, re.M)


def test_the_registry_reads_its_scene_files_once_and_lists_a_broken_plugin(tmp_path, monkeypatch, capsys,
                                                                          fresh_registry):
    _install_plugin(tmp_path, monkeypatch, "bad-scenes", "broken = no_such_module:SCENE")
    read = []
    real = scenes.load_spec
    monkeypatch.setattr(scenes, "load_spec", lambda p: read.append(p) or real(p))
    assert main(["scene", "list"]) == 0 and main(["scene", "list"]) == 0
    assert len(read) == len(list(scenes.DATA_DIR.glob("*.toml")))  # on the first listing only
    out = capsys.readouterr().out
    assert re.search(r"^broken +entry point\n +scene 'broken' of no_such_module:SCENE cannot be loaded: "
                     r"ModuleNotFoundError", out, re.M)
    assert scenes.find("towel").name == "towel_stack" and scenes.find("broken") is None


def test_a_task_names_its_scene_file_relative_to_itself(tmp_path):
    (tmp_path / "scenes").mkdir()
    (tmp_path / "scenes" / "box.toml").write_text(BOX.read_text(encoding="utf-8"), encoding="utf-8")
    text = (TASKS / "pinch_lift.prim").read_text(encoding="utf-8").replace(
        "scene box_pinch_lift", 'scene "scenes/box.toml"')
    (tmp_path / "t.prim").write_text(text, encoding="utf-8")
    doc = api.load(tmp_path / "t.prim")
    assert doc.ok and doc.task.scene == "scenes/box.toml"
    assert 'scene "scenes/box.toml"' in api.format_task_text(doc.task)  # fmt keeps the quotes
    p = plan(tmp_path / "t.prim", YASKAWA)
    assert p.problem is None, p.message
    assert p.scene.path == str((tmp_path / "scenes" / "box.toml").resolve())
    (tmp_path / "t2.prim").write_text(text.replace("scenes/box.toml", "scenes/none.toml"), encoding="utf-8")
    p = plan(tmp_path / "t2.prim", YASKAWA)
    assert p.problem == "scene" and "scene file 'scenes/none.toml' not found (relative to" in p.message


def test_the_towel_scene_refuses_a_box_task_before_any_trial(capsys):
    p = plan(TASKS / "pinch_lift.prim", YASKAWA, "towel_stack")
    assert p.problem == "scene" and p.program is None
    assert [d.code for d in p.diagnostics] == ["C010"] * 3
    assert str(p.diagnostics[0].span).endswith("pinch_lift.prim:14:1")
    assert main(["run", str(TASKS / "pinch_lift.prim"), "--hand", YASKAWA, "--scene", "towel"]) == 2
    err = capsys.readouterr().err
    assert "error[C010]: task face 1 has normal (0, -1, 0), but face 1 of scene 'towel_stack' faces (0, 0, 1)" in err
    assert "no trial was run" in err and "Traceback" not in err


def test_a_face_or_finger_the_scene_lacks(tmp_path):
    text = (TASKS / "pinch_lift.prim").read_text(encoding="utf-8")
    (tmp_path / "f.prim").write_text(text.replace('face 3 "top of the box" normal (0, 0, 1)',
                                                  'face 3 "top of the box" normal (0, 0, 1)\n'
                                                  'face 4 "the bottom" normal (0, 0, -1)'), encoding="utf-8")
    p = plan(tmp_path / "f.prim", YASKAWA)
    assert p.problem == "scene"
    assert [(d.code, d.span.line) for d in p.diagnostics] == [("C010", 17)]
    assert "scene 'box_pinch_lift' has no task face 4 (its faces: 1, 2, 3)" in p.diagnostics[0].message
    (tmp_path / "g.prim").write_text(text.replace("f2", "f9"), encoding="utf-8")
    p = plan(tmp_path / "g.prim", YASKAWA)
    assert [d.message for d in p.diagnostics] == [
        "scene 'box_pinch_lift' has no place for finger 'f9' (its fingers: f1, f2)"]


def test_a_bad_scene_file_stops_the_run_with_located_errors(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(BOX.read_text(encoding="utf-8").replace('mass = "40..120 g"', 'mass = "40..120"'), encoding="utf-8")
    rc = main(["run", str(TASKS / "pinch_lift.prim"), "--hand", YASKAWA, "--scene", str(bad)])
    err = capsys.readouterr().err
    assert rc == 2
    line = bad.read_text(encoding="utf-8").splitlines().index('mass = "40..120"') + 1
    assert f"{bad}:{line}:9: error[C005]: '40..120' has no unit" in err and "^" in err
    assert "trial" not in err.split("error[C005]")[0] and "Traceback" not in err


@pytest.mark.parametrize("task", ["pinch_lift.prim", "peg_in_hole.prim", "sheet.prim"])
def test_the_shipped_tasks_are_feasible_on_their_bench_hand(task):
    hand = "fig6_minimal" if task == "sheet.prim" else "yaskawa_4f"
    p = plan(TASKS / task, ROOT / "hand_profiles" / f"{hand}.toml")
    assert p.problem is None, p.message
    assert p.mapping.feasible


def test_the_readme_tutorial_task_is_tasks_sheet_prim():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    block = readme.split("Save it as `sheet.prim`:\n\n```prim\n", 1)[1].split("```", 1)[0]
    shipped = (TASKS / "sheet.prim").read_text(encoding="utf-8").split("\n", 1)[1]  # past its comment
    assert block == shipped
    assert "scene sheet_on_table" in block
    assert "primdsl run sheet.prim --hand fig6_minimal" in readme


def test_a_kit_from_an_entry_point_gives_its_offer_and_aliases_and_travels(tmp_path, monkeypatch, fresh_registry):
    import pickle

    (tmp_path / "kit_scene.py").write_text('"""a kit for a test"""\nNAME = "kitty"\nFACES = {1: (0, 0, 1)}\n'
                                           'FINGERS = ["f1"]\nALIASES = ("kit_alias",)\n', encoding="utf-8")
    _install_plugin(tmp_path, monkeypatch, "kit-scene", "kitty = kit_scene")
    assert scenes.find("kit_alias") is None  # an alias is known once its scene is loaded
    e = scenes.find("KITTY")
    assert e.description == "a kit for a test" and e.offer.faces == {"1": (0, 0, 1)} and e.offer.fingers == ("f1",)
    assert scenes.find("kit_alias") == e and pickle.loads(pickle.dumps(e)).kit().NAME == "kitty"
