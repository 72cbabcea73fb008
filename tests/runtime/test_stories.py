"""Story files are checked like hand profiles: every problem located (file:line:col) with
its code, in one StoryError, before the run; never a traceback. The cases are the
fuzzer's, minimised."""
from __future__ import annotations

import os
import subprocess
import sys
import threading

import pytest

from conftest import TASKS
from primdsl import api
from primdsl.runtime import StoryError, default_story, load_story

CAP = TASKS / "childproof_cap.prim"


@pytest.fixture(scope="module")
def program():
    program, diags = api.lower_document(api.load(CAP))
    assert program is not None, api.render(diags)
    return program


def problems(tmp_path, text: str | bytes, program=None) -> list[tuple[str, int, int, str]]:
    path = tmp_path / "s.toml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8"))
    with pytest.raises(StoryError) as caught:
        load_story(path, None, program)
    return [(d.code, d.span.line if d.span else 0, d.span.col if d.span else 0, d.message) for d in caught.value.diagnostics]


READING = '[[reading]]\nstate = "test_free"\nfinger = "F0"\n'


@pytest.mark.parametrize("line, code, col, words", [
    ("force = [1.0]", "V090", 9, "three numbers"),
    ("force = []", "V090", 9, "three numbers"),
    ('force = "123"', "V090", 9, 'got "123"'),
    ("force = [1, 2, true]", "V090", 9, "a number expected, got true"),
    ("force = [nan, 0, 0]", "V091", 9, "finite"),
    ("force = [0, inf, 0]", "V091", 9, "finite"),
    ("force = [0, 0, 1e309]", "V091", 9, "finite"),
    ("force = [0, 0, 1e7]", "V093", 9, "limit"),
])
def test_force_must_be_three_finite_numbers(tmp_path, line, code, col, words):
    (got,) = problems(tmp_path, READING + line + "\n")
    assert got[:3] == (code, 4, col) and words in got[3] and got[3].startswith("reading[0].force:")


@pytest.mark.parametrize("line, code, words", [
    ("after = -1", "V092", "must not be negative"),
    ("after = nan", "V091", "finite"),
    ('after = "soon"', "V090", "a number expected"),
    ("visits = [0]", "V092", "count from 1"),
    ("visits = [1.5]", "V090", "whole numbers"),
    ("visits = [true]", "V090", "whole numbers"),
    ("visits = 2", "V090", "a list of visit numbers"),
])
def test_after_and_visits(tmp_path, line, code, words):
    (got,) = problems(tmp_path, READING + "force = [0, 0, 1]\n" + line + "\n")
    assert got[0] == code and got[1] == 5 and words in got[3]


SEARCH = '[[search]]\nstate = "C"\nfinger = "f2"\n'


@pytest.mark.parametrize("line, code, words", [
    ('axis = "w"', "V090", "x, y or z"),
    ('stroke_axis = "x"', "V090", "along the face"),
    ("gaps_mm = [1e308]", "V093", "limit"),
    ("gaps_mm = [-inf]", "V091", "finite"),
    ('gaps_mm = "12"', "V090", "a list of stroke positions"),
    ("top_mm = nan", "V091", "finite"),
    ("sign = 0.5", "V090", "1 or -1"),
    ("depth = 3", "V090", "unknown key 'depth'"),
])
def test_search_profiles(tmp_path, line, code, words):
    (got,) = problems(tmp_path, SEARCH + line + "\n")
    assert got[0] == code and got[1] == 4 and words in got[3]


def test_a_huge_gap_list_is_refused(tmp_path):
    (got,) = problems(tmp_path, SEARCH + "gaps_mm = [" + ", ".join(["1"] * 1001) + "]\n")
    assert got[0] == "V093" and "1001 gaps" in got[3]


def test_names_are_checked_against_the_program(tmp_path, program):
    got = problems(tmp_path, '[[reading]]\nstate = "test_fre"\nfinger = "F9"\nforce = [0, 0, 1]\n'
                             '[[reading]]\nstate = "grasp_failed"\nfinger = "F0"\nforce = [0, 0, 1]\n', program)
    assert [(c, line, col) for c, line, col, _ in got] == [("N004", 2, 9), ("N002", 3, 10), ("N004", 6, 9)]
    assert "did you mean 'test_free'" in got[0][3] and "a failure" in got[2][3]
    # the program's own states (an acquisition, a transition's step) are states a story may name
    ok = tmp_path / "ok.toml"
    ok.write_text('[[reading]]\nstate = "grasp.close.F0"\nfinger = "F0"\nforce = [0, 0, 1]\n'
                  '[[reading]]\nstate = "press_turn->regrasp.release"\nfinger = "F1"\nforce = [0, 1, 0]\n')
    story = load_story(ok, default_story(program), program)
    assert {(r.state, r.finger) for r in story.readings} >= {("grasp.close.F0", "F0"), ("press_turn->regrasp.release", "F1")}


def test_every_problem_of_a_file_at_once_in_file_order(tmp_path):
    got = problems(tmp_path, 'colour = "red"\ndescription = 3\n' + READING + "force = [1.0]\nafter = -1\n")
    assert [(c, line) for c, line, _, _ in got] == [("V090", 1), ("V090", 2), ("V090", 6), ("V092", 7)]
    assert "unknown key 'colour'" in got[0][3]


def test_missing_keys_and_wrong_tables(tmp_path):
    got = problems(tmp_path, '[[reading]]\nstate = "A"\n')
    assert {m for _, _, _, m in got} == {"reading[0]: missing key 'finger'", "reading[0]: missing key 'force'"}
    (got,) = problems(tmp_path, '[reading]\nstate = "A"\n')
    assert got[0] == "V090" and "[[reading]] tables expected" in got[3]


@pytest.mark.parametrize("data, line", [
    ('name = "café"\n'.encode("latin-1"), 1),
    ('name = "x"\n'.encode("utf-16"), 1),
    (b'name = "x"\n' + bytes(range(128, 256)), 2),
])
def test_a_story_not_in_utf8_is_f002(tmp_path, data, line):
    (got,) = problems(tmp_path, data)
    assert got[0] == "F002" and got[1] == line and "not UTF-8" in got[3]


def test_nesting_and_syntax(tmp_path):
    (got,) = problems(tmp_path, "a = " + "[" * 1000 + "]" * 1000 + "\n")
    assert got[:3] == ("F090", 1, 37) and "nested more than 32" in got[3]
    (got,) = problems(tmp_path, 'name = "x"\n[[reading]\n')
    assert got[:2] == ("F090", 2) and got[3].startswith("not TOML:")


def test_unreadable_paths(tmp_path):
    with pytest.raises(StoryError, match="F001.*no such file"):
        load_story(tmp_path / "nope.toml")
    with pytest.raises(StoryError, match="F001.*is a directory"):
        load_story(tmp_path)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_a_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "story.toml"
    os.mkfifo(fifo)
    outcome: list = []
    worker = threading.Thread(target=lambda: outcome.append(pytest.raises(StoryError, load_story, fifo)), daemon=True)
    worker.start()
    worker.join(5)
    assert outcome and "not a regular file" in str(outcome[0].value)


def test_the_cli_prints_located_errors_and_exits_1(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(READING + 'force = [1.0]\n[[search]]\nstate = "press_turn"\nfinger = "F1"\naxis = "w"\n')
    done = subprocess.run([sys.executable, "-m", "primdsl", "dryrun", str(CAP), "--story", str(bad)],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 1 and "Traceback" not in done.stderr and "internal error" not in done.stderr
    assert f"{bad}:4:9: error[V090]: reading[0].force" in done.stderr
    assert f"{bad}:8:8: error[V090]: search[0].axis" in done.stderr
    assert " 4 | force = [1.0]" in done.stderr


def test_a_device_and_a_huge_file_are_refused_unread(tmp_path):
    if os.path.exists("/dev/zero"):  # read, it would never end
        with pytest.raises(StoryError, match=r"F001\]: /dev/zero: not a regular file"):
            load_story("/dev/zero")
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * 1_000_001)
    with pytest.raises(StoryError, match="1,000,001 bytes; a story file may have 1,000,000"):
        load_story(big)
