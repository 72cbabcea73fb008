"""The log-roll follows the tip's shape: a pad moves straight by r*theta, a round tip on
the arc about the object's axis (its centre stays radius + tip radius from the axis); its
normal motion takes a fixed surface's hold and yields to a force."""
from __future__ import annotations

import math

import pytest

from primdsl import api
from primdsl.backend import FingerInfo
from primdsl.runtime.interpreter import Interpreter
from primdsl.runtime.scripted import ScriptedBackend

TASK = '''task t
finger F0
finger F1
face 1 "left" normal (0, -1, 0)
face 2 "right" normal (0, 1, 0)
import "michelman"
param r = 16 mm
state A {
    Grasp12(F0, F1), Roll12(F0, F1)
    set Grasp {
        acquire = false
    }
    set Roll12 {
        radius = r
        angle = 90 deg
        speed = 60 mm/s
    }
}
'''


def lowered(text: str = TASK):
    doc = api.loads(text)
    assert not doc.errors, doc.render()
    program, diags = api.lower_document(doc)
    assert program is not None and not [d for d in diags if d.severity == "error"], api.render(diags, doc.sources)
    return program


def targets(program, infos, start=None):
    """(x target, x speed, y target, y speed) per finger, evaluated as the run would, the
    tips where `start` puts them (the cap's axis at the origin)."""
    it = Interpreter(program, ScriptedBackend(infos, start=start))
    fingers = program.state("A").fingers
    out = {}
    for f in ("F0", "F1"):
        x, y = fingers[f]["x"], fingers[f]["y"]
        out[f] = (it.compile(x.target)(), it.compile(x.speed)(),
                  it.compile(y.target)() if y.mode == "p" else None, it.compile(y.speed)() if y.mode == "p" else None)
    return out


def test_a_pad_rolls_straight_by_r_theta():
    t = targets(lowered(), [FingerInfo("F0", tip_radius=0.005), FingerInfo("F1", tip_radius=0.005)])
    L = 0.016 * math.pi / 2
    assert t["F0"][0] == pytest.approx(L, abs=1e-12) and t["F1"][0] == pytest.approx(-L, abs=1e-12)
    assert t["F0"][2] == 0.0 and t["F0"][1] == pytest.approx(0.06)


def rounds(tip):
    return [FingerInfo("F0", tip_radius=tip, tip_flat=()), FingerInfo("F1", tip_radius=tip, tip_flat=())]


@pytest.mark.parametrize("tip", [0.012, 0.010])
def test_a_round_tip_rolls_on_the_arc_about_the_axis(tip):
    rho, L = 0.016 + tip, 0.016 * math.pi / 2
    # across the axis (the cap pushed 3 mm toward F0: the axis is the tips' middle)
    t = targets(lowered(), rounds(tip), start={"F0": (0.0, -rho - 0.003, 0.0), "F1": (0.0, rho - 0.003, 0.0)})
    x, vx, y, vy = t["F0"]
    # the end of the stroke is on the circle of radius rho about the axis, an arc of length L
    assert x > 0 and y > 0  # along +x, and toward the object (F0's inward normal is +y)
    assert math.hypot(x, rho - y) == pytest.approx(rho, rel=1e-9)
    assert rho * math.atan2(x, rho - y) == pytest.approx(L, rel=1e-9)
    assert vy / vx == pytest.approx(y / x, rel=1e-9)  # both axes arrive together
    assert t["F1"][0] == pytest.approx(-x)
    assert t["F1"][2] is None  # F1's y stays the grasp's force: it follows the surface


def test_a_roll_from_half_back_ends_half_forward():
    rho, L = 0.028, 0.016 * math.pi / 2
    b = L / rho / 2  # the tips half a roll back: F0 at -90 deg - b about the axis, F1 opposite
    f0 = (-rho * math.sin(b), -rho * math.cos(b), 0.0)
    t = targets(lowered(), rounds(0.012), start={"F0": f0, "F1": (-f0[0], -f0[1], 0.0)})
    x, _, y, _ = t["F0"]
    assert x == pytest.approx(2 * rho * math.sin(b), rel=1e-9) and y == pytest.approx(0.0, abs=1e-12)
    assert t["F1"][0] == pytest.approx(-x, rel=1e-9)


def test_the_arc_takes_the_fixed_surface_and_yields_to_the_force():
    st = lowered().state("A").fingers
    assert st["F0"]["y"].mode == "p" and st["F0"]["y"].relative and "Roll12" in st["F0"]["y"].source
    assert st["F1"]["y"].mode == "f" and st["F1"]["y"].force.value < 0
    # a strong trajectory of another action on the axis still conflicts with nothing: the roll yields
    text = TASK.replace("Grasp12(F0, F1), Roll12(F0, F1)", "Press1(F0), Roll12(F0, F1)").replace(
        "    set Grasp {\n        acquire = false\n    }\n", "")
    st = lowered(text).state("A").fingers
    assert st["F0"]["y"].mode == "f"


def test_the_pf_table_shows_the_pads_stroke_and_names_the_arc():
    from primdsl.lower.printer import table
    rows = "\n".join(table(lowered().state("A")))
    f0 = next(line for line in rows.splitlines() if line.strip().startswith("F0"))
    assert "p(+25.13 mm; arc if round)" in f0 and "p(arc if round)" in f0
    assert "sin" not in rows and "position" not in rows
