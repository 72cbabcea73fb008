"""A long dry run stays cheap: the scripted backend of `dry_run` follows ramps (a guarded
move is sent once, not every period) and looks a state's story up once on entry."""
from __future__ import annotations

from primdsl import api
from primdsl.runtime import ScriptedBackend, Story, load_story, run_program
from primdsl.runtime.scripted import Reading

TASK = '''task longmove
finger a
finger b
face 1 normal (0, -1, 0)
face 2 normal (0, 1, 0)
face 3 normal (0, 0, 1)
state grip {
    Grasp12(a, b)
    set Grasp {
        force = 2 N
        acquire = false
    }
}
transition grip -> lifted {
    touch a on 3 speed 1 mm/s until force(a, 3) > 0.5 N
    timeout 60 s -> slow
}
state lifted {
    Press3(a)
}
failure slow
'''

NEVER = '''name = "never"
[[reading]]
state = "grip->lifted"
finger = "a"
force = [0.0, 0.0, 0.0]
'''


def test_a_long_guarded_move_is_sent_once_not_every_period(tmp_path, monkeypatch):
    (tmp_path / "t.prim").write_text(TASK)
    (tmp_path / "never.toml").write_text(NEVER)
    sent: list = []
    command = ScriptedBackend.command

    def counting(self, finger, axis, cmd):
        sent.append((finger, axis))
        command(self, finger, axis, cmd)

    monkeypatch.setattr(ScriptedBackend, "command", counting)
    run, diags = api.dry_run(api.load(tmp_path / "t.prim"), tmp_path / "never.toml")
    assert run is not None, api.render(diags)
    r = run.result
    assert r.failure == "slow" and r.ticks > 60_000
    assert r.transitions[-1].time > 60.0
    # the touch moves a's z the whole minute: without ramps that is 60,000 commands
    assert len(sent) < 100


def test_readings_looked_up_on_entry_follow_visits_and_after():
    be = ScriptedBackend(["f"], Story(readings=[
        Reading("S", "f", (1.0, 0.0, 0.0), after=0.01),
        Reading("S", "f", (0.0, 2.0, 0.0), visits=(2,)),
        Reading("T", "f", (0.0, 0.0, 3.0)),
    ]), control_period=0.005)
    be.enter_state("S")
    assert be.force("f") == (0.0, 0.0, 0.0)
    be.step(), be.step()
    assert be.force("f") == (1.0, 0.0, 0.0)
    be.enter_state("T")
    assert be.force("f") == (0.0, 0.0, 3.0) and be.force("g") == (0.0, 0.0, 0.0)
    be.enter_state("S")  # the second visit
    assert be.force("f") == (0.0, 2.0, 0.0)
    be.step(), be.step()
    assert be.force("f") == (1.0, 2.0, 0.0)
