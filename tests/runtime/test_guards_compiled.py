"""The compiled guards: every kind of `all`/`any` agrees with Python's `all`/`any`, a
reading is taken from the backend at most once a period however many guards use it, and a
component guard reads what the backend reports."""
from __future__ import annotations

import itertools

import pytest

from primdsl.lower import program as P
from primdsl.runtime.interpreter import Interpreter

from test_runtime import HEAD, program_of


class CountingBackend:
    """Force and position readings that count how often they are read."""

    control_period = 0.001

    def __init__(self) -> None:
        self.reads = {"force": 0, "position": 0}
        self.f = (1.0, -2.0, 3.0)
        self.p = (0.01, 0.02, 0.03)

    def fingers(self):
        from primdsl.backend import FingerInfo
        return [FingerInfo("f1"), FingerInfo("f2")]

    def force(self, who):
        self.reads["force"] += 1
        return self.f

    def position(self, who):
        self.reads["position"] += 1
        return self.p


def interp():
    prog = program_of(HEAD + "state A {\n    Support1(f1)\n}\n")
    it = Interpreter(prog, CountingBackend())
    it.t = 0.0
    return it


def truth(v: bool) -> P.PCond:
    return P.PTrue() if v else P.PNot(item=P.PTrue())


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_all_and_any_of_n_items_agree_with_python(n):
    it = interp()
    for values in itertools.product([False, True], repeat=n):
        items = tuple(truth(v) for v in values)
        assert it.compile_cond(P.PAll(items=items))() is all(values), values
        assert it.compile_cond(P.PAny(items=items))() is any(values), values


def test_a_reading_is_taken_once_a_period_and_components_are_the_backends():
    it = interp()
    be = it.be
    fz = P.Measure(func="force", args=("f1",), component="z")
    fy = P.Measure(func="force", args=("f1",), component="y")
    on = P.Measure(func="force_on", args=("f1",), normal=(0.0, -1.0, 0.0))
    px = P.Measure(func="position", args=("f1",), component="x")
    guards = [it.compile_cond(P.PCompare(op=">", left=fz, right=P.Const(value=2.5))),
              it.compile_cond(P.PCompare(op="<", left=fy, right=P.Const(value=-1.5))),
              it.compile_cond(P.PCompare(op=">=", left=on, right=P.Const(value=2.0))),
              it.compile_cond(P.PCompare(op="==", left=px, right=P.Const(value=0.01)))]
    assert [g() for g in guards] == [True, True, True, True]
    assert be.reads == {"force": 1, "position": 1}
    be.f = (0.0, 0.0, 0.0)
    assert [g() for g in guards] == [True, True, True, True]  # the same period: cached
    it._fcache.clear()  # the next period (the loop clears the caches)
    it._pcache.clear()
    assert [g() for g in guards] == [False, False, False, True]
    assert be.reads == {"force": 2, "position": 2}
