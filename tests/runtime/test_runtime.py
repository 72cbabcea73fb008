"""The interpreter and the scripted backend: dry runs of the seed tasks, stories that
exercise loops and failures, and the run-time semantics of states (trajectories,
guards, bounds, senses, timeouts, faults)."""
from __future__ import annotations

import pytest

from conftest import TASKS
from primdsl import api
from primdsl.backend import AxisCommand, BackendFault
from primdsl.runtime import ScriptedBackend, Story, default_story, load_story, run_program

HEAD = '''task t
finger f1
finger f2
face 1 "top" normal (0, 0, 1)
face 3 "back" normal (-1, 0, 0)
'''


def program_of(text: str):
    doc = api.loads(text)
    assert doc.ok, doc.render()
    program, diags = api.lower_document(doc)
    assert program is not None, api.render(diags)
    return program


def path(result) -> list[str]:
    return [t.target for t in result.transitions]


@pytest.mark.parametrize("task", ["towel_picking", "childproof_cap", "lighter", "cell_phone"])
def test_default_story_reaches_the_goal(task):
    run, diags = api.dry_run(api.load(TASKS / f"{task}.prim"))
    assert run is not None, api.render(diags)
    assert run.result.success, run.text()
    assert path(run.result)[-1] == "done"


def test_towel_default_story_visits_the_papers_action_states_in_order():
    run, _ = api.dry_run(api.load(TASKS / "towel_picking.prim"))
    main = [s for s in path(run.result) if s in "ABCDEF" and len(s) == 1]
    assert main == ["B", "C", "D", "E", "F"]
    assert run.result.results["Search3.found"] == 1.0 and "gap_z" in run.result.values


@pytest.mark.parametrize("story, outcome", [
    ("threads_hold_twice", None),
    ("never_free", "loop_bound_exceeded"),
    ("no_grasp", "grasp_failed"),
])
def test_cap_stories(story, outcome):
    run, _ = api.dry_run(api.load(TASKS / "childproof_cap.prim"), story)
    assert run.result.failure == outcome, run.text()
    tests = [t for t in run.result.transitions if t.source == "test_free"]
    if story == "threads_hold_twice":
        assert [t.target.split(".")[0] for t in tests] == ["test_free->regrasp", "test_free->regrasp", "lift"]
    if story == "never_free":
        assert run.result.state == "test_free" and len(tests) == 17  # 16 allowed regrasps, then the bound


@pytest.mark.parametrize("story, outcome, state", [
    ("no_gap", "gap_missed", "C"),
    ("stack_missing", "stack_not_found", "A.probe"),
])
def test_towel_failure_stories(story, outcome, state):
    run, _ = api.dry_run(api.load(TASKS / "towel_picking.prim"), story)
    assert run.result.failure == outcome and run.result.state == state
    assert run.result.span is not None and run.result.span.file.endswith("towel_picking.prim")


def test_trajectory_arrives_at_its_target_at_its_speed():
    program = program_of(HEAD + "state A {\n    Support1(f1)\n    move f1 by (10 mm, 0 mm, 0 mm) speed 10 mm/s\n}\n")
    be = ScriptedBackend(program.fingers, default_story(program), control_period=0.01)
    r = run_program(program, be)
    assert r.success
    assert be.position("f1")[0] == pytest.approx(0.010)
    assert 0.95 <= r.time <= 1.1  # 10 mm at 10 mm/s


def test_guarded_move_stops_on_its_guard_and_senses():
    program = program_of(HEAD + """failure lost
state A {
    Support1(f1)
    step probe {
        move f2 along +x speed 20 mm/s
        when force(f2).x > 0.3 N -> found
        timeout 2 s -> lost
    }
    step found {
        hold f2
        sense x0 = position(f2).x
    }
}
""")
    story = Story(readings=[])
    from primdsl.runtime import Reading

    story.readings.append(Reading(state="A.probe", finger="f2", force=(0.5, 0.0, 0.0), after=0.5))
    be = ScriptedBackend(program.fingers, story, control_period=0.001)
    r = run_program(program, be)
    assert r.success, r
    assert r.values["x0"] == pytest.approx(0.010, abs=0.0005)  # 0.5 s at 20 mm/s


def test_timeout_goes_to_its_failure_with_the_source_line():
    program = program_of(HEAD + "failure lost\nstate A {\n    Support1(f1)\n    move f2 along +x speed 20 mm/s until contact(f2)\n    timeout 0.5 s -> lost\n}\n")
    r = run_program(program, ScriptedBackend(program.fingers, Story(), control_period=0.001))
    assert r.failure == "lost" and r.span.line == 9
    assert r.time == pytest.approx(0.5, abs=0.01)


def test_bounded_loop_runs_its_bound_then_fails():
    program = program_of(HEAD + """state A {
    Support1(f1)
    step a {
        move f1 by (1 mm, 0 mm, 0 mm) speed 10 mm/s
        then a at most 3
    }
}
""")
    r = run_program(program, ScriptedBackend(program.fingers, Story(), control_period=0.001))
    assert r.failure == "loop_bound_exceeded"
    assert path(r).count("A.a") == 4  # entered once, then the edge back taken 3 times


class Exploding(ScriptedBackend):
    def step(self) -> None:
        if self.t > 0.05:
            raise BackendFault("NaN in qacc", kind="simulation_unstable")
        super().step()


def test_a_backend_fault_ends_the_run_as_a_classified_failure():
    program = program_of(HEAD + "state A {\n    Support1(f1)\n    move f1 by (10 mm, 0 mm, 0 mm) speed 10 mm/s\n}\n")
    r = run_program(program, Exploding(program.fingers, Story(), control_period=0.01))
    assert not r.success and r.failure == "simulation_unstable" and "NaN" in r.message


def test_only_changed_setpoints_are_sent():
    program = program_of(HEAD + "state A {\n    Support1(f1)\n    move f1 by (5 mm, 0 mm, 0 mm) speed 10 mm/s\n}\n")

    class Counting(ScriptedBackend):
        sent: list = []

        def command(self, finger: str, axis: str, cmd: AxisCommand) -> None:
            self.sent.append((finger, axis))
            super().command(finger, axis, cmd)

    be = Counting(program.fingers, Story(), control_period=0.01)
    run_program(program, be)
    moving = sum(1 for f, a in be.sent if (f, a) == ("f1", "x"))
    still = sum(1 for f, a in be.sent if (f, a) == ("f2", "y"))
    assert moving >= 40 and still <= 3


def test_story_files_are_checked():
    from primdsl.runtime import StoryError

    with pytest.raises(StoryError):
        load_story(TASKS / "towel_picking.prim")


def _traced(program, story, ramps: bool):
    be = ScriptedBackend(program.fingers, story, control_period=0.001, ramps=ramps)
    trace: list = []
    sent = [0]
    command = be.command

    def counting(finger, axis, cmd):
        sent[0] += 1
        command(finger, axis, cmd)

    be.command = counting  # type: ignore[method-assign]
    step = be.step

    def tracing():  # where the fingertips are after each period: what the guards read next
        step()
        trace.append((be.state, *(be.position(f) for f in program.fingers)))

    be.step = tracing  # type: ignore[method-assign]
    r = run_program(program, be, max_time=600.0)
    return r, trace, sent[0]


@pytest.mark.parametrize("task", ["towel_picking", "childproof_cap"])
def test_a_backend_that_follows_ramps_gets_the_same_episode_from_fewer_commands(task):
    """Ramps, goals and dithers moved into the backend: the same transitions at the same
    ticks and the same fingertip path (perfect tracking), from a fraction of the commands."""
    from primdsl.runtime import default_story

    program = program_of((TASKS / f"{task}.prim").read_text())
    story = default_story(program)
    r0, t0, n0 = _traced(program, story, ramps=False)
    r1, t1, n1 = _traced(program, story, ramps=True)
    assert r0.success and r1.success and r0.ticks == r1.ticks
    assert [(t.source, t.target, t.reason) for t in r0.transitions] == [(t.source, t.target, t.reason) for t in r1.transitions]
    assert [t.time for t in r0.transitions] == pytest.approx([t.time for t in r1.transitions], abs=1e-9)
    assert len(t0) == len(t1)
    worst = max(abs(a - b) for row0, row1 in zip(t0, t1) for p0, p1 in zip(row0[1:], row1[1:]) for a, b in zip(p0, p1))
    # 20 um: period-by-period setpoints sum rounding errors a ramp does not (1e-15 m), and
    # the towel's search, smoothing a step-shaped story, moves its gap by 14 um for it
    assert worst < 2e-5
    assert n1 * 10 < n0


@pytest.mark.parametrize("guard, stops_at", [
    ("contact(f2)", 0.2),              # the default: over 0.1 N, the first reading at 0.2 s
    ("contact(f2, 0.3 N)", 0.5),       # over 0.3 N: the second
    ("contact(f2, 2 * 0.25 N)", None),  # over 0.5 N: never (0.4 N at most), the timeout
])
def test_contact_fires_over_its_threshold(guard, stops_at):
    from primdsl.runtime import Reading

    program = program_of(HEAD + f"""failure lost
state A {{
    Support1(f1)
    step probe {{
        move f2 along +x speed 20 mm/s
        when {guard} -> found
        timeout 1 s -> lost
    }}
    step found {{
        hold f2
    }}
}}
""")
    story = Story(readings=[Reading(state="A.probe", finger="f2", force=(0.2, 0.0, 0.0), after=0.2),
                            Reading(state="A.probe", finger="f2", force=(0.2, 0.0, 0.0), after=0.5)])
    r = run_program(program, ScriptedBackend(program.fingers, story, control_period=0.001))
    left = next(t for t in r.transitions if t.source == "A.probe")
    if stops_at is None:
        assert r.failure == "lost" and left.time == pytest.approx(1.0, abs=0.002)
    else:
        assert r.success and left.target == "A.found" and left.time == pytest.approx(stops_at, abs=0.002)


@pytest.mark.parametrize("arg, code", [("0.3", "U003"), ("3 mm", "U001"), ("0.3 N, 1 N", "A002")])
def test_contact_threshold_is_a_force(arg, code):
    doc = api.loads(HEAD + f"state A {{\n    Support1(f1)\n    move f2 along +x speed 20 mm/s until contact(f2, {arg})\n    timeout 1 s -> A\n}}\n")
    assert code in {d.code for d in doc.diagnostics if d.is_error}, doc.render()
