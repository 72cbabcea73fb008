"""`insert` (A.9): the push pauses while its force is over `push_limit`; along the face's
normal (an impedance axis) an up-and-down motion, and once wedged (push force over
`wedge_force`) a lift force along the face's inward normal, opposite to the contact
force the face puts on the finger. Held back (paused) for `stall_time` in all since it
last made `stall_distance` of progress: result `stalled` (the retry guard watches it);
a push that creeps while mostly held back counts, one that moves freely does not."""
from __future__ import annotations

from ...lower import program as P
from .base import AXES, ActivityType, AxisDriver, register_activity


class Insert:
    def __init__(self, drv: AxisDriver, act: P.Activity) -> None:
        self.drv, self.act = drv, act
        p = act.params
        self.finger, self.axis = act.finger, act.axis
        self.amp, self.freq = p.get("amplitude", 0.0), p.get("frequency", 0.0)
        self.push_limit, self.wedge, self.lift = p.get("push_limit", 0.0), p.get("wedge_force", 0.0), p.get("lift_force", 0.0)
        self.stall_time, self.stall_distance = p.get("stall_time", 0.0), p.get("stall_distance", 0.001)
        self.pi = int(p.get("push_axis", 0))
        self.psign = p.get("push_sign", 1.0)
        self.push_axis = AXES[self.pi]
        self.t0 = drv.t
        self.mean = 0.0
        self.paused_for = 0.0  # time the push has been held since the last real progress
        self.ref_x = drv.position(act.finger)[self.pi]
        self.stalled = False
        self.lift_along = act.sign * self.lift
        self._force, self._position = drv.force, drv.position
        self._arrived = False  # the push has arrived (it stays so for the rest of the state)
        self._lift = None  # the lift force last set (the activity owns its axis' force while it runs)
        drv.set_result(act.action, "stalled", 0.0)
        drv.dither(act.finger, act.axis, self.amp, self.freq, self.t0)

    def tick(self) -> None:
        finger, pi = self.finger, self.pi
        mean = self.mean
        mean = self.mean = mean + 0.1 * (self._force(finger)[pi] * self.psign - mean)  # about 10 periods of averaging
        arrived = self._arrived
        if not arrived:
            arrived = self._arrived = self.drv.arrived(finger, self.push_axis)
        if self.push_limit > 0 and mean > self.push_limit and not arrived:
            self.drv.hold_back(finger, self.push_axis)  # hold the push where it is
            self.paused_for += self.drv.dt
        x = self._position(finger)[pi]
        if arrived or abs(x - self.ref_x) >= self.stall_distance:
            self.ref_x, self.paused_for = x, 0.0  # real progress: start counting again
        elif self.stall_time > 0 and self.paused_for >= self.stall_time and not self.stalled:
            self.stalled = True
            self.drv.set_result(self.act.action, "stalled", 1.0)
        lift = self.lift_along if mean > self.wedge else 0.0
        if lift != self._lift:
            self._lift = lift
            self.drv.set_force(finger, self.axis, lift)

    def finish(self) -> None:
        self.drv.stop_dither(self.finger, self.axis)
        self.drv.set_force(self.finger, self.axis, 0.0)


ACTIVITY = register_activity(ActivityType("insert", "a force-limited push with an up-and-down motion, lifting once wedged", Insert))
