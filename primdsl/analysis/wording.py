"""The words of a report, shared by its JSON, text, Markdown and HTML forms."""
from __future__ import annotations

from typing import TYPE_CHECKING, Iterable

from .results import Feasibility, FingerRequirement, Reason

if TYPE_CHECKING:  # pragma: no cover
    from .reports import Report


def finger_dict(need: FingerRequirement) -> dict:
    return {"fixed": need.fixed, "dof": need.dof, "plane": need.plane, "force_sensor": need.force_sensor,
            "motion": need.motion, "axes": list(need.axes) if need.axes is not None else None,
            "driven": list(need.driven) if need.driven is not None else None, "max_force": need.max_force,
            "reasons": [reason_dict(r) for r in need.reasons]}


def reason_dict(r: Reason) -> dict:
    return {"requirement": r.requirement, "state": r.state, "primitive": r.primitive, "text": r.text}


def describe(need: FingerRequirement) -> str:
    """'fixed to the palm (0 DOF), force sensor' / '2 DOF in the x-z plane, force sensor'."""
    if need.fixed:
        what = "fixed to the palm (0 DOF)"
    else:
        where = {"line": " along a line", "space": " in space", "plane": " in a plane", "none": ""}[need.motion]
        if need.plane:
            where = f" in the {need.plane[0]}-{need.plane[1]} plane"
        what = f"{need.dof} DOF{where}"
    return what + (", force sensor" if need.force_sensor else ", no force sensor")


def summary(rep: "Report") -> str:
    """One sentence, as the paper ends Sec. V."""
    req = rep.requirements
    n = req.independent_fingers
    parts = []
    for name, need in req.fingers.items():
        text = describe(need).replace(", force sensor", " with a force sensor").replace(", no force sensor", "")
        parts.append(f"{name} {text}")
    fingers = len(req.fingers)
    head = (f"A hand for {rep.task} needs {fingers} finger{'s' if fingers != 1 else ''}, "
            f"{n} of them moving independently")
    return head + (": " + "; ".join(parts) + "." if parts else ".")


def grouped(reasons: Iterable[Reason]) -> list[tuple[str | None, str]]:
    """(requirement, line) with the states of equal reasons joined: 'Press1(f1) in B, C, D: ...'."""
    groups: dict[tuple, list[str]] = {}
    for r in reasons:
        key = (r.requirement, r.primitive, r.text)
        groups.setdefault(key, [])
        if r.state is not None and r.state not in groups[key]:
            groups[key].append(r.state)
    out = []
    for (requirement, primitive, text), states in groups.items():
        where = f" in {', '.join(states)}" if states else ""
        out.append((requirement, f"{primitive}{where}: {text}" if primitive else
                    (f"{', '.join(states)}: {text}" if states else text)))
    return out


def unmet_by(f: Feasibility, fingers: Iterable[str]) -> dict[str, list[str]]:
    """A hand's unmet requirements sorted by what they concern: 'hand', 'pairs' or a task finger."""
    names = list(fingers)
    out: dict[str, list[str]] = {"hand": [], "pairs": [], **{n: [] for n in names}}
    for text in f.unmet:
        owner = next((n for n in names if text.startswith(f"{n} needs ")), None)
        if owner is not None:
            out[owner].append(text)
        elif " must move independently;" in text:
            out["pairs"].append(text)
        else:
            out["hand"].append(text)
    return out
