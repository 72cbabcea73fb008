"""The activity interface: `AxisDriver` (what the interpreter offers an activity),
`Activity` (what it runs), `ActivityType` and the table `ACTIVITIES` (see the package
docstring)."""
from __future__ import annotations

from typing import Callable, Protocol

from ...diagnostics import Diagnostic, error
from ...lower import program as P
from ...names import AXES, AXIS_INDEX
from ...records import record
from ...registry import Registry

__all__ = ["AXES", "AXIS_INDEX", "AxisDriver", "Activity", "ActivityType", "ACTIVITIES", "register_activity",
           "find_activity", "check_activities"]

Vec3 = tuple[float, float, float]


class AxisDriver(Protocol):
    """What the interpreter offers a running activity. Readings are this period's (cached,
    from the backend); changes to an axis are sent to the backend this period.

    `t` (s, now), `dt` (s, the control period), `position(finger)` and `force(finger)`
    (task frame, m and N, as `Backend` reads them), `commanded_force(finger, axis)` (the
    axis' reference force as the state set it or an activity changed it),
    `arrived(finger, axis)` (its trajectory has reached its goal), `hold_back(finger,
    axis)` (its trajectory waits this period: a paused push), `set_force(finger, axis,
    force)` (a new reference force for an f or i axis), `dither(finger, axis, amplitude,
    frequency, t0)` and `stop_dither(finger, axis)` (an up-and-down motion of amplitude *
    sin(2 pi frequency (t - t0)) added to its setpoint), `set_result(action, name,
    value)` (a primitive result, ``Search3.gap``), `log_search(action, stroke, force)`
    (for `RunResult.search`).
    """

    t: float
    dt: float

    def position(self, finger: str) -> Vec3: ...
    def force(self, finger: str) -> Vec3: ...
    def commanded_force(self, finger: str, axis: str) -> float: ...
    def arrived(self, finger: str, axis: str) -> bool: ...
    def hold_back(self, finger: str, axis: str) -> None: ...
    def set_force(self, finger: str, axis: str, force: float) -> None: ...
    def dither(self, finger: str, axis: str, amplitude: float, frequency: float, t0: float) -> None: ...
    def stop_dither(self, finger: str, axis: str) -> None: ...
    def set_result(self, action: str, name: str, value: float) -> None: ...
    def log_search(self, action: str, stroke: list[float], force: list[float]) -> None: ...


class Activity(Protocol):
    """A running activity: `tick()` every control period of its state (before the guards
    are decided), `finish()` once when the state is left (it may be called again)."""

    def tick(self) -> None: ...
    def finish(self) -> None: ...


@record(kw_only=False)
class ActivityType:
    """An activity kind (`P.Activity.kind`, as a lowering emits it), what it does, and
    `start(driver, activity)`, called on entering a state, returning the running `Activity`."""

    kind: str
    doc: str
    start: Callable[[AxisDriver, P.Activity], Activity]


#: every activity by kind: the built-in ones and those of the entry-point group
#: `primdsl.activities`
ACTIVITIES: Registry[ActivityType] = Registry("primdsl.activities", "activity", ActivityType)


def register_activity(activity: ActivityType, *, replace: bool = False) -> ActivityType:
    """Add an activity kind to `ACTIVITIES` (a kind taken already is an error unless `replace`)."""
    return ACTIVITIES.add(getattr(activity, "kind", ""), activity, source=getattr(activity, "start", None),
                          replace=replace)


def find_activity(kind: str) -> ActivityType | str:
    """The activity of `kind`, or why there is none (unknown, or its entry point fails)."""
    return ACTIVITIES.find(kind)


def check_activities(program: P.Program) -> list[Diagnostic]:
    """K009 for every activity of the program whose kind no registered activity runs."""
    out = []
    for st in program.states:
        for a in st.activities:
            found = find_activity(a.kind)
            if isinstance(found, str):
                out.append(error("K009", f"'{st.name}': {a.action} needs a run-time activity: {found}", st.span,
                                 help="register one with primdsl.runtime.activities.register_activity or the "
                                      "entry-point group primdsl.activities"))
    return out
