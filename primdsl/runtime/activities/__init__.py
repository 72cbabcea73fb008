"""Run-time activities: behaviour beyond fixed setpoints, one module each, by kind.

A lowering emits a `P.Activity` of some kind (``search``, ``insert``); `ACTIVITIES` maps
the kind to an `ActivityType` whose `start(driver, activity)` the interpreter calls on
entering the state with an `AxisDriver` (see `base`); the running activity `tick()`s every
period and `finish()`es when the state is left. A kind with no activity is an error when
the program is compiled (K009, `check_activities`). A package adds one with
`register_activity(ActivityType(...))` or through the entry-point group
``primdsl.activities``; docs/architecture.md, "Adding a primitive and its lowering".
"""
from __future__ import annotations

from .base import ACTIVITIES, Activity, ActivityType, AxisDriver, check_activities, find_activity, register_activity
from . import search, insert  # noqa: E401,F401  the built-in activities  isort:skip

__all__ = ["ACTIVITIES", "Activity", "ActivityType", "AxisDriver", "check_activities", "find_activity", "register_activity"]
