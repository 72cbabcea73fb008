"""The backend's speed check: a speed over `max_speed` either way, or NaN, is a fault."""
from __future__ import annotations

import math

import pytest

from primdsl.backend import BackendFault

from test_rig import backend


@pytest.mark.parametrize("v", [500.0, -500.0, math.nan, math.inf, -math.inf])
def test_speed_check_faults_on_absurd_or_bad_speeds(v):
    b = backend(speed_check_every=1)
    b._qvel[0] = v
    with pytest.raises(BackendFault) as err:
        b._check_speed(0.0)
    assert err.value.kind == "simulation_unstable"


def test_speed_check_passes_speeds_within_the_limit():
    b = backend(speed_check_every=1, max_speed=100.0)
    b._qvel[:] = 0.0
    b._qvel[0] = -99.0
    b._check_speed(0.0)  # no fault
    b._qvel[0] = -101.0
    with pytest.raises(BackendFault):
        b._check_speed(0.0)


def test_speed_check_judges_each_speed_not_their_norm():
    b = backend(speed_check_every=1, max_speed=100.0)
    b._qvel[:] = 0.0
    b._qvel[:2] = 90.0, -90.0  # the norm is over the limit, no speed is
    b._check_speed(0.0)  # no fault
    b._qvel[1] = math.nan
    with pytest.raises(BackendFault):
        b._check_speed(0.0)
