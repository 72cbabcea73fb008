"""docs/scenes.md's tutorial: its scene file checks as the page says, is the scene
`primdsl scene new` writes, and runs the box task in simulation."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from primdsl.cli import main
from primdsl.sim.run import plan, run_trial
from primdsl.sim.scenes.spec import load_scene_file, scene_from_text

ROOT = Path(__file__).resolve().parents[3]
DOC = (ROOT / "docs" / "scenes.md").read_text(encoding="utf-8")


def tutorial_file() -> str:
    part = DOC.split("## Tutorial", 1)[1].split("\n## ", 1)[0]
    return "\n".join(re.findall(r"```toml\n(.*?)```", part, re.S))


def test_the_tutorial_file_checks_and_its_error_example_is_true(tmp_path, capsys):
    text = tutorial_file()
    box = tmp_path / "box.toml"
    box.write_text(text, encoding="utf-8")
    assert main(["scene", "check", str(box)]) == 0
    assert f"ok: {box}: scene 'my_box', 2 bodies, 3 faces, 2 fingers" in capsys.readouterr().out
    _, diags = scene_from_text(text.replace('mass = "50..80 g"', 'mass = "50..80"'), "box.toml")
    said = re.search(r"`(box\.toml:\d+:\d+: error\[C005\]: [^`]*)`", DOC)[1]
    assert f"{diags[0].span}: error[{diags[0].code}]: {diags[0].message}" == said
    empty = tmp_path / "empty.toml"
    empty.write_text("", encoding="utf-8")
    assert main(["scene", "check", str(empty)]) == 1
    err = capsys.readouterr().err
    assert "error[C003]: the scene file needs 'name'" in err and "error[C003]: the scene file needs 'verdict'" in err


def test_the_tutorial_file_is_the_template_less_its_comments(tmp_path):
    new = tmp_path / "new.toml"
    assert main(["scene", "new", "my_box", "-o", str(new)]) == 0
    a, _ = scene_from_text(tutorial_file(), "doc.toml")
    b, _ = load_scene_file(new)
    key = lambda s: ([(x.name, x.shape, x.size, x.pos, x.free, x.mass, x.friction) for x in s.bodies],  # noqa: E731
                     [(f.id, f.body, f.side) for f in s.faces], [(f.name, f.start, f.radius) for f in s.fingers],
                     s.success.text, s.otherwise, [(f.cls, f.when.text) for f in s.failures], s.palm)
    assert key(a) == key(b)


@pytest.mark.sim
def test_the_tutorial_scene_runs_the_box_task(tmp_path):
    box = tmp_path / "box.toml"
    box.write_text(tutorial_file(), encoding="utf-8")
    p = plan(ROOT / "tasks" / "pinch_lift.prim", ROOT / "hand_profiles" / "yaskawa_4f.toml", str(box))
    assert p.problem is None, p.message
    r = run_trial(p, 0)
    assert r.success, r.detail
