"""`search`: records (stroke position, normal force) of the finger while it strokes the
face, ends the stroke once the face has ended, and finds the gaps when the state ends
(results `gap`, `found`, `gaps`, `ended`)."""
from __future__ import annotations

import math

from ...lower import program as P
from .base import AXIS_INDEX, ActivityType, AxisDriver, register_activity


class Search:
    def __init__(self, drv: AxisDriver, act: P.Activity) -> None:
        self.drv, self.act = drv, act
        self.stroke: list[float] = []
        self.force: list[float] = []
        self.si = AXIS_INDEX[act.stroke_axis or "z"]
        self.ni = AXIS_INDEX[act.axis]
        self.inward = math.copysign(1.0, act.sign) if act.sign else 1.0
        p = act.params
        self.end_force, self.end_distance = p.get("end_force", 0.0), p.get("end_distance", 0.0)
        self.contact_force = 2 * self.end_force  # over it the finger is on the face
        self.seen_contact = False
        self.low_since: float | None = None
        self.done = False
        drv.set_result(act.action, "ended", 0.0)
        # the sign of the normal axis: the force into the face is positive
        self.into = 1.0 if drv.commanded_force(act.finger, act.axis) >= 0 else -1.0

    def tick(self) -> None:
        finger = self.act.finger
        pos = self.drv.position(finger)[self.si]
        fn = self.drv.force(finger)[self.ni] * self.into
        self.stroke.append(pos)
        self.force.append(fn)
        if fn > self.contact_force:
            self.seen_contact = True
            self.low_since = None
        elif self.seen_contact and fn < self.end_force and self.end_distance > 0:
            if self.low_since is None:
                self.low_since = pos
            elif abs(pos - self.low_since) >= self.end_distance:
                self.drv.set_result(self.act.action, "ended", 1.0)

    def finish(self) -> None:
        if self.done:
            return
        self.done = True
        from ...patterns import detect_gaps

        p = self.act.params
        kw = {k: p[k] for k in ("smooth", "prominence", "merge", "min_rise", "climb") if p.get(k)}
        res = detect_gaps(self.stroke, self.force, **kw)
        label, drv = self.act.action, self.drv
        drv.set_result(label, "gaps", float(len(res.gaps)))
        drv.set_result(label, "found", 1.0 if res.gaps else 0.0)
        if res.gaps:
            drv.set_result(label, "gap", float(res.top_gap))
        drv.log_search(label, self.stroke, self.force)


ACTIVITY = register_activity(ActivityType("search", "record the force along the stroke; find the gaps at the end", Search))
