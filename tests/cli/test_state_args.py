"""`check --state` with the numbers the fuzzer tried: an infinite face id (1e400 reads as
inf) is an error; 'inf' and 'nan' where a name goes are names; nothing is an internal
error."""
from __future__ import annotations

import pytest

from primdsl import api


@pytest.mark.parametrize("arg, code", [
    ("A: Press[1e400](f1)", "P008"),
    ("A: Press[1e400, 2](f1, f2)", "P008"),
    ("A: Press[1.5](f1)", "P008"),
    ("A: Press[-1](f1)", "P001"),
    ("A:", "P004"),
])
def test_bad_numbers_in_a_state_argument_are_located_errors(cli, arg, code):
    doc = api.check_states([arg])
    assert [d.code for d in doc.errors] == [code]
    assert doc.errors[0].span is not None and doc.errors[0].span.file == "<state 1>"
    status, out, err = cli("check", "--state", arg)
    assert status == 1 and f"error[{code}]" in out and "internal error" not in err


@pytest.mark.parametrize("arg", ["A: Press[inf](f1)", "inf: Press1(nan)", "A: Press[1e3](f1)"])
def test_inf_and_nan_as_names_are_names(cli, arg):
    assert api.check_states([arg]).ok
    assert cli("check", "--state", arg)[0] == 0
