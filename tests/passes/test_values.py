"""`primdsl.passes.values.Folder`: parameters folded to SI once, cycles M008."""
from __future__ import annotations

import pytest

from primdsl.diagnostics import Sink
from primdsl.passes.values import Folder, unit_scale

from passes_helpers import scoped


def test_parameters_fold_to_si_through_their_definitions() -> None:
    scope, sink = scoped("param a = 2 * b\nparam b = 15 mm\nparam v = (1, 2, 3) N/mm\n")
    folder = Folder(scope, sink)
    assert sink.items == []
    assert folder.param("a") == pytest.approx(0.030) and folder.param("b") == pytest.approx(0.015)
    assert folder.param("v") == pytest.approx((1000.0, 2000.0, 3000.0))
    assert unit_scale("deg") == pytest.approx(3.141592653589793 / 180)


def test_a_value_known_only_at_run_time_folds_to_none() -> None:
    scope, sink = scoped("param a = position(f1).z + 1 mm\n")
    assert Folder(scope, sink).param("a") is None and sink.items == []


def test_a_cycle_is_one_m008_and_the_rest_folds() -> None:
    scope, sink = scoped("param a = b\nparam b = a\nparam c = 3 N\n")
    folder = Folder(scope, Sink())
    assert folder.param("a") is None and folder.param("c") == 3.0
    assert [d.code for d in folder.sink.items] == ["M008"]
