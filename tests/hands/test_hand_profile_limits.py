"""Hand profiles the fuzzer broke: deep nesting (refused before tomllib recurses), a bool
for a DOF count, infinite and negative figures; each a `file:line` message, and through
the CLI one H003 error with exit 1."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from primdsl.hands import ProfileError, default_profiles_dir, profile_from_text
from primdsl.hands.load import MAX_TOML_DEPTH, toml_nesting

BASE = (default_profiles_dir() / "fig6_minimal.toml").read_text(encoding="utf-8")


def _problems(text: str) -> list[str]:
    with pytest.raises(ProfileError) as caught:
        profile_from_text(text, "p.toml")
    return caught.value.messages


def test_an_array_nested_1000_deep_is_one_located_message():
    assert _problems("a = " + "[" * 1000 + "]" * 1000) == [f"p.toml:1:{4 + MAX_TOML_DEPTH + 1}: nested more than {MAX_TOML_DEPTH} levels deep"]


def test_coupled_nested_500_deep_is_refused_at_its_line():
    text = BASE.replace("[arm]", "coupled = " + "[" * 500 + '"f1"' + "]" * 500 + "\n\n[arm]")
    line = text.splitlines().index(next(x for x in text.splitlines() if x.startswith("coupled"))) + 1
    (message,) = _problems(text)
    assert message.startswith(f"p.toml:{line}:") and "nested more than" in message


def test_coupled_nested_within_the_limit_is_a_type_error_cut_short():
    text = BASE.replace("[arm]", "coupled = " + "[" * 30 + '"f1"' + "]" * 30 + "\n\n[arm]")
    (message,) = _problems(text)
    assert "coupled[0][0]: input should be a valid string" in message and len(message) < 160


def test_brackets_in_strings_and_comments_do_not_count():
    text = 'a = "' + "[" * 100 + '"\nb = 1 # ' + "{" * 100 + "\nc = '''\n" + "[" * 100 + "\n'''\n"
    assert toml_nesting(text) is None


def test_a_bool_is_not_a_dof_count():
    (message,) = _problems(BASE.replace("dof = 2", "dof = true"))
    assert "finger[1].dof: value error, a DOF count is a whole number, not true" in message


@pytest.mark.parametrize("key, value, words", [
    ("max_force", "nan", "finite number"),
    ("max_force", "inf", "finite number"),
    ("radius", "-inf", "finite number"),
    ("max_force", "-3.0", "greater than 0"),
    ("radius", "0", "greater than 0"),
])
def test_figures_that_must_be_finite_and_positive(key, value, words):
    text = BASE.replace("dof = 2", f"dof = 2\n{key} = {value}")
    line = text.splitlines().index(f"{key} = {value}") + 1
    (message,) = _problems(text)
    assert message.startswith(f"p.toml:{line}: finger[1].{key}:") and words in message


def test_the_cli_reports_a_deep_profile_in_one_line(tmp_path: Path):
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 1000 + "]" * 1000)
    task = Path(__file__).parents[2] / "tasks" / "towel_picking.prim"
    for command in (["compile", str(task), "--hand", str(deep)], ["report", str(task), "--hand", str(deep)]):
        done = subprocess.run([sys.executable, "-m", "primdsl", *command], capture_output=True, text=True, timeout=60)
        assert done.returncode == 1, done.stderr
        assert "nested more than" in done.stderr and "Traceback" not in done.stderr and "internal error" not in done.stderr
