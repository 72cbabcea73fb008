"""`primdsl sweep` and `primdsl tune`: the grid (a product of params, the same seeds a
point), their JSON, the --out files and --resume, the best values and their --set line,
and bad input: one line, exit 2, no trial started."""
from __future__ import annotations

import json
import shlex
from pathlib import Path

import pytest

from primdsl.cli import main
from primdsl.sim import sweep as S
from primdsl.sim.run import wilson

pytestmark = pytest.mark.sim
ROOT = Path(__file__).resolve().parents[2]
TASK = ROOT / "tasks" / "childproof_cap.prim"
UTAH = str(ROOT / "hand_profiles" / "utah_mit.toml")


@pytest.fixture(scope="module")
def bound1(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("task") / "cap_bound1.prim"
    p.write_text(TASK.read_text(encoding="utf-8").replace("at most 16", "at most 1"), encoding="utf-8")
    return p


def test_parse_range():
    r = S.parse_range("f_grasp=2..10 N:5")
    assert (r.name, r.low, r.high, r.unit, r.n) == ("f_grasp", 2.0, 10.0, "N", 5)
    assert r.values() == [2.0, 4.0, 6.0, 8.0, 10.0] and r.setting(4.0) == "f_grasp=4 N"
    assert S.parse_range("eps=500 um..2 mm:2").values() == [500.0, 2000.0]  # HIGH in LOW's unit
    assert S.parse_range("f=1 N..3 N", grid=False).n == 0
    grid = S.grid([S.parse_range("a=1 N..2 N:2"), S.parse_range("b=1 mm..3 mm:3")])
    assert len(grid) == 6 and grid[0] == {"a": 1.0, "b": 1.0} and grid[-1] == {"a": 2.0, "b": 3.0}


BAD = [
    (["--param", "f_grap=2 N..10 N:2"], "no parameter 'f_grap' to set; did you mean 'f_grasp'?"),
    (["--param", "f_grasp=2..10:2"], "'f_grasp' is a force (N)"),
    (["--param", "f_grasp=10 N..2 N:2"], "LOW is above HIGH"),
    (["--param", "f_grasp=2 N..10 N:0"], "N must be at least 1"),
    (["--param", "f_grasp=2 mm..10 mm:2"], "not a length (mm)"),
    (["--param", "f_grasp=2 N..10 N:2", "--param", "f_grasp=1 N..2 N:2"], "given twice"),
    (["--param", "f_grasp=2 N..10 N:2", "--engine", "ray", "--address", "127.0.0.1:1"], "cannot reach a Ray cluster"),
]


@pytest.mark.parametrize("extra,words", BAD)
def test_bad_input_is_one_line_and_starts_no_trial(extra, words, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["sweep", str(TASK), "--hand", UTAH, "--trials", "1", "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert words in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert not out.exists()  # nothing journalled: no trial started


@pytest.mark.parametrize("extra,words", [
    (["--param", "f_grasp=2 N..10 N", "--param", "f_z=1 N..3 N", "--budget", "1"], "below the number of parameters"),
    (["--param", "f_grasp=2 N..10 N:3", "--budget", "4", "--trials", "1"], "without :N"),
    (["--param", "f_grasp=2 N..2 N", "--budget", "4", "--trials", "1"], "an empty range"),
    (["--param", "f_grasp=2 N..10 N", "--budget", "4", "--trials", "5"], "fewer than the 1 parameters"),
])
def test_tune_bad_input(extra, words, capsys):
    assert main(["tune", str(TASK), "--hand", UTAH, *extra]) == 2
    err = capsys.readouterr().err
    assert words in err and len(err.strip().splitlines()) == 1, err


def test_sweep_json_out_and_resume(bound1, tmp_path, capsys):
    out = tmp_path / "out"
    args = ["sweep", str(bound1), "--hand", UTAH, "--param", "f_grasp=4 N..8 N:2", "--param", "f_z=2 N..3 N:2",
            "--trials", "2", "--seed", "3", "--jobs", "2", "--format", "json", "--out", str(out)]
    assert main(args) == 0
    d = json.loads(capsys.readouterr().out)
    assert [p["values"] for p in d["points"]] == [{"f_grasp": 4.0, "f_z": 2.0}, {"f_grasp": 4.0, "f_z": 3.0},
                                                   {"f_grasp": 8.0, "f_z": 2.0}, {"f_grasp": 8.0, "f_z": 3.0}]
    assert d["seeds"] == [3, 4] and [x["name"] for x in d["params"]] == ["f_grasp", "f_z"]
    for p in d["points"]:
        assert p["trials"] == 2 and p["successes"] == 0 and p["failures"] == {"loop_bound_exceeded": 2}
        assert p["ci95"] == [round(x, 6) for x in wilson(0, 2)] and p["success_rate"] == 0.0
    rows = [json.loads(x) for x in (out / "trials.jsonl").read_text(encoding="utf-8").splitlines()]
    assert sorted((tuple(r["values"].values()), r["seed"]) for r in rows) == sorted(
        (tuple(p["values"].values()), s) for p in d["points"] for s in (3, 4))
    # the same seeds at every point
    sims = {tuple(r["values"].values()): [] for r in rows}
    for r in sorted(rows, key=lambda r: r["seed"]):
        sims[tuple(r["values"].values())].append(r["seed"])
    assert all(v == [3, 4] for v in sims.values())
    assert json.loads((out / "sweep.json").read_text(encoding="utf-8"))["points"] == d["points"]
    pytest.importorskip("matplotlib")
    assert (out / "success.png").stat().st_size > 10_000  # the heat map
    assert main(args + ["--resume"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["resumed"] == 8 and again["points"] == d["points"]


def test_sweep_one_param_plot(bound1, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    out = tmp_path / "one"
    assert main(["sweep", str(bound1), "--hand", UTAH, "--param", "f_grasp=4 N..8 N:3", "--trials", "1",
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "f_grasp (N)" in text and "0/1" in text and (out / "success.png").stat().st_size > 10_000


def test_tune_finds_values_with_units_and_the_set_line(capsys):
    pytest.importorskip("optuna")
    assert main(["tune", str(TASK), "--hand", UTAH, "--param", "f_grasp=1 N..9 N", "--budget", "3",
                 "--trials", "1", "--seed", "2", "--format", "json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["trials"] <= 3 and len(d["study"]) == 3 and d["importance"] == {"f_grasp": 1.0}
    value, unit = d["best"]["f_grasp"].split()
    assert unit == "N" and 1.0 <= float(value) <= 9.0
    best = max(d["study"], key=lambda r: r["lower_bound"])
    assert d["lower_bound"] == best["lower_bound"] == round(wilson(best["successes"], best["trials"])[0], 6)
    assert shlex.split(d["set"]) == ["--set", f"f_grasp={value} N"]
