"""Stills and video of a trial: rendered offscreen from the trial that ran (the trial ends
as it does without pictures); the options' usage errors come before any trial."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

from primdsl.cli import main
from primdsl.sim import pictures
from primdsl.sim.run import plan, run_trial
from primdsl.sim.sweep import run_trials

pytestmark = pytest.mark.sim
ROOT = Path(__file__).resolve().parents[3]
TASK = ROOT / "tasks" / "pinch_lift.prim"
YASKAWA = str(ROOT / "hand_profiles" / "yaskawa_4f.toml")


@pytest.fixture(scope="module")
def gl():
    try:
        pictures.check_gl()
    except pictures.RenderError as exc:
        pytest.skip(f"no offscreen OpenGL here: {exc}")


def test_stills_at_every_state_and_the_verdict_from_the_trial_that_ran(gl, tmp_path):
    p = plan(TASK, YASKAWA)
    bare = run_trial(p, 1)
    cap = pictures.Capture(stills=tmp_path / "stills", size=(160, 120))
    s = run_trials(p, 1, 1, capture=cap)
    r = s.results[0]
    assert (r.success, r.sim_s, r.measures) == (bare.success, bare.sim_s, bare.measures)
    states = [m.state for m in r.marks]
    assert [x["state"] for x in s.frames["stills"]] == states + ["verdict"]
    for k, x in enumerate(s.frames["stills"]):
        data = Path(x["path"]).read_bytes()
        assert Path(x["path"]).name.startswith(f"{k:02d}_") and data[:8] == b"\x89PNG\r\n\x1a\n"
        assert len(data) > 1000  # a picture, not an empty frame
    assert s.to_dict()["stills"] == s.frames["stills"]


def test_a_video_of_the_first_trial(gl, tmp_path, capsys):
    out = tmp_path / "v.mp4"
    rc = main(["run", str(TASK), "--hand", YASKAWA, "--video", str(out), "--size", "160x120", "--fps", "20",
               "--trials", "2", "-q"])
    text = capsys.readouterr().out
    assert rc == 0 and out.stat().st_size > 1000
    line = next(x for x in text.splitlines() if x.startswith("video:"))
    frames = int(line.split("(")[1].split()[0])
    assert 25 <= frames <= 45  # about 1.7 s of simulated time at 20 fps, and the verdict's frame


def test_the_options_usage_errors_come_before_any_trial(gl, tmp_path, capsys, monkeypatch):
    assert main(["run", str(TASK), "--hand", YASKAWA, "--stills", str(tmp_path), "--size", "big"]) == 2
    assert "--size must be WxH" in capsys.readouterr().err
    assert main(["run", str(TASK), "--hand", YASKAWA, "--stills", str(tmp_path), "--camera", "ceiling"]) == 2
    err = capsys.readouterr().err
    assert "the scene has no camera 'ceiling'; cameras: default, front" in err and "trial 1" not in err
    monkeypatch.setattr(pictures, "video_available", lambda: False)
    assert main(["run", str(TASK), "--hand", YASKAWA, "--video", str(tmp_path / "v.mp4")]) == 2
    err = capsys.readouterr().err
    assert err.strip() == ("primdsl: --video needs imageio and imageio-ffmpeg, which is not installed: "
                           "pip install 'primdsl[video]'")


def test_no_offscreen_opengl_is_said_plainly(monkeypatch):
    import ctypes.util

    monkeypatch.delenv("MUJOCO_GL", raising=False)
    monkeypatch.delitem(sys.modules, "mujoco")
    monkeypatch.setattr(ctypes.util, "find_library", lambda name: None)
    with pytest.raises(pictures.RenderError, match="needs EGL .* or OSMesa"):
        pictures.prepare_gl()
