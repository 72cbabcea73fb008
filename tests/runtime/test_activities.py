"""Run-time activities by kind: a kind nothing runs is refused when compiling (K009) and
fails a hand-built program's run, never runs as something else; a registered activity
acts through the interpreter's `AxisDriver`; the one ramp arithmetic."""
from __future__ import annotations

import pytest

from primdsl import api
from primdsl import units as U
from primdsl.backend import AxisCommand, FingerInfo, ramp
from primdsl.lower import program as P
from primdsl.lowerings import LOWERINGS, Lowering, quantity, register_lowering
from primdsl.runtime import ScriptedBackend, run_program
from primdsl.runtime.activities import ACTIVITIES, ActivityType, check_activities, register_activity

TASK = '''task t
finger f1
face 1 "top" normal (0, 0, 1)

primitive Buzz "press, with an activity of kind {kind}" {{
    force = true
    dof = 1
    motion = line
    arm = true
    env = false
    actors = 1
    lowers = buzz_{kind}
}}

state A {{
    Buzz1(f1)
}}
'''


def _lowering(kind: str) -> Lowering:
    def lower(ctx):
        after = ctx.setting("after")  # a number, or in terms of the hand: P.Activity.settings
        for i, f in ctx.fingers:
            axis, sign = ctx.normal(i)
            ctx.claim(f, axis, P.AxisProgram(mode="f", force=ctx.scaled(ctx.param("force"), sign), source=ctx.text, span=ctx.span))
            ctx.hold_rest(f, {axis})
            ctx.activities.append(P.Activity(kind=kind, action=ctx.label, finger=f, axis=axis,
                                             **({"params": {"after": after}} if isinstance(after, float)
                                                else {"params": {"after": 0.0}, "settings": {"after": after}})))
        ctx.done.append(P.PCompare(op=">=", left=P.Measure(func="elapsed"), right=P.Const(value=0.05)))

    return Lowering(f"buzz_{kind}", "a press with an activity",
                    (quantity("force", U.FORCE, 1.0, "force"), quantity("after", U.TIME, 0.02, "when to soften")),
                    {"done": "bool"}, lower)


class _Soften:
    """After `after` s, halve the axis' force and say so in a result."""

    def __init__(self, driver, act):
        self.driver, self.act, self.t0, self.done = driver, act, driver.t, False
        driver.set_result(act.action, "softened", 0.0)

    def tick(self):
        d, a = self.driver, self.act
        if not self.done and d.t - self.t0 >= a.params["after"] - 1e-9:
            self.done = True
            d.set_force(a.finger, a.axis, d.commanded_force(a.finger, a.axis) / 2)
            d.set_result(a.action, "softened", 1.0)

    def finish(self):
        pass


@pytest.fixture
def kinds(monkeypatch):
    """Register a lowering emitting activities of a kind (and an activity for it); the
    tables are put back after the test."""
    for reg in (LOWERINGS, ACTIVITIES):
        monkeypatch.setattr(reg, "_entries", dict(reg._entries))
        monkeypatch.setattr(reg, "_origin", dict(reg._origin))

    def make(kind: str, activity=None):
        register_lowering(_lowering(kind))
        if activity is not None:
            register_activity(ActivityType(kind, "for a test", activity))
        return kind

    return make


def test_a_kind_nothing_runs_is_an_error_when_compiling(kinds):
    doc = api.loads(TASK.format(kind=kinds("wobble_test")))
    k009 = [d for d in doc.diagnostics if d.code == "K009"]
    assert len(k009) == 1 and k009[0].is_error and "unknown activity 'wobble_test'" in k009[0].message, doc.render()
    assert k009[0].span is not None and k009[0].span.line == 15  # the state it is in
    program, diags = api.compile(doc)
    assert program is None and "K009" in {d.code for d in diags}


def test_a_hand_built_program_with_such_a_kind_fails_its_run_and_inserts_nothing(kinds):
    kind = kinds("wobble_test2", _Soften)
    program, diags = api.compile(api.loads(TASK.format(kind=kind)))
    assert program is not None, api.render(diags)
    del ACTIVITIES._entries[kind]  # as if the program came from a JSON file of another installation
    assert [d.code for d in check_activities(program)] == ["K009"]
    be = ScriptedBackend(program.fingers)
    r = run_program(program, be)
    assert not r.success and r.failure == "program_error" and "wobble_test2" in r.message
    assert all(c.dither == 0.0 for c in be.commands.values())


def test_a_registered_activity_acts_through_the_driver(kinds):
    kind = kinds("soften_test", _Soften)
    program, diags = api.compile(api.loads(TASK.format(kind=kind).replace("Buzz1(f1)\n", "Buzz1(f1)\n    set Buzz {\n        force = 2 N\n    }\n")))
    assert program is not None, api.render(diags)
    be = ScriptedBackend(program.fingers)
    seen = []
    r = run_program(program, be, on_tick=lambda it: seen.append(be.commands[("f1", "z")]))
    assert r.success and r.results["Buzz1.softened"] == 1.0
    assert seen[0] == AxisCommand("f", force=-2.0)
    assert seen[-1] == AxisCommand("f", force=-1.0)  # still a force command, at half the force
    assert 18 <= sum(c.force == -2.0 for c in seen) <= 22  # 20 ms at the full force


@pytest.mark.parametrize("after, radius, periods", [("0.02 s", 0.004, 20), ("radius(f1) * 5 s/m", 0.004, 20),
                                                   ("radius(f1) * 5 s/m", 0.006, 30)])
def test_a_setting_written_in_terms_of_the_hand_is_known_when_the_trial_starts(kinds, after, radius, periods):
    """A primitive's setting may read the hand's constants (`radius(f)`): the program keeps
    the expression (`Activity.settings`) and the interpreter evaluates it against the
    backend's fingertip when the state is entered; one read from a sensed value stays M010
    (tests/lower/test_lower.py)."""
    kind = kinds("soften_test3", _Soften)
    text = TASK.format(kind=kind).replace("Buzz1(f1)\n", f"Buzz1(f1)\n    set Buzz {{\n        force = 2 N\n        after = {after}\n    }}\n")
    program, diags = api.compile(api.loads(text))
    assert program is not None, api.render(diags)
    (act,) = program.state("A").activities
    assert bool(act.settings) == ("radius" in after)
    be = ScriptedBackend([FingerInfo("f1", tip_radius=radius)])
    seen = []
    r = run_program(program, be, on_tick=lambda it: seen.append(be.commands[("f1", "z")]))
    assert r.success and r.results["Buzz1.softened"] == 1.0
    assert periods - 2 <= sum(c.force == -2.0 for c in seen) <= periods + 2  # softened after `after`


def test_ramp_is_the_setpoint_of_a_command():
    assert ramp(0.0, 0.001, 2, 0.0035) == pytest.approx(0.002)
    assert ramp(0.0, 0.001, 5, 0.0035) == 0.0035  # held at the goal
    assert ramp(0.0, -0.001, 5, -0.0035) == -0.0035  # from either side
    assert ramp(0.0, -0.001, 5, None) == pytest.approx(-0.005)  # no goal: on and on
    cmd = AxisCommand("p", position=0.01, velocity=-0.02, goal=0.0)
    for k in range(0, 700, 7):
        assert cmd.setpoint(k, 0.001) == ramp(0.01, -0.02 * 0.001, k, 0.0)
