"""`Report`: Table I, constraint states, requirements and feasibility of one task, in four formats.

`report(doc, hands)` gathers everything `primdsl report` prints; `Report.to_json()` is the
stable JSON of the issue (keys `task`, `table`, `constraint_states`, `requirements` with
`independent_fingers` and `fingers`, `feasibility`; further keys may be added, these stay),
`to_text()` fits a terminal (88 columns), `to_markdown()` and `to_html()` (one
self-contained file with the state graph as inline SVG) are for documents.

What holds: `to_json()` is `json.dumps(to_dict())`; the JSON of the CLI equals the API's
for the same document and hands; building a report imports neither mujoco, numpy nor
matplotlib.
"""
from __future__ import annotations

import json
from typing import Iterable, Mapping

from ..records import record
from ..graphs.model import Graph
from .model import Feasibility, FingerRequirement, HandRequirements, Reason
from .table import TableOne


@record
class Report:
    table: TableOne
    requirements: HandRequirements
    feasibility: tuple[Feasibility, ...] = ()
    graph: Graph | None = None

    @property
    def task(self) -> str:
        return self.table.task

    @property
    def constraint_states(self) -> dict[str, str | None]:
        return {r.state: r.constraint for r in self.table.rows}

    def to_dict(self) -> dict:
        req = self.requirements
        return {
            "task": self.task,
            "description": self.table.description,
            "plane": self.table.plane,
            "fingers": list(self.table.fingers),
            "table": self.table.as_dict(),
            "alternatives": {
                r.state: {"used": r.alternative + 1, "of": r.alternatives, "form": r.form, "why": r.why}
                for r in self.table.rows if r.alternative is not None
            },
            "constraint_states": self.constraint_states,
            "requirements": {
                "independent_fingers": req.independent_fingers,
                "independent_pairs": [list(p) for p in req.independent_pairs],
                "arm": req.arm,
                "fingers": {name: _finger_dict(need) for name, need in req.fingers.items()},
                "reasons": [_reason_dict(r) for r in req.reasons],
                "summary": summary(self),
            },
            "feasibility": [f.model_dump(mode="json") for f in self.feasibility],
        }

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent, ensure_ascii=False)

    def to_text(self, width: int = 88) -> str:
        from .render_text import text_report

        return text_report(self, width)

    def to_markdown(self) -> str:
        from .render_text import markdown_report

        return markdown_report(self)

    def to_html(self) -> str:
        from .render_html import html_report

        return html_report(self)

    def render(self, fmt: str) -> str:
        """The report in `fmt`: text, md, html or json."""
        if fmt == "json":
            return self.to_json() + "\n"
        return {"text": self.to_text, "md": self.to_markdown, "html": self.to_html}[fmt]()


def report(doc, hands: Iterable | Mapping = (), program=None) -> Report:
    """The report of a checked document on the given hands: `HandProfile`s, profile
    paths, MJCF models or shipped profile names ("fig6_minimal"). The requirements come
    from the document's lowered `program` (default: the one loaded with it)."""
    from .matching import fit, resolve_hand, variants
    from .task_graph import task_graph
    from .derivation import derive, fixed_sets, program_of
    from .table import table_one

    program = program_of(doc, program)
    table = table_one(doc)
    best = fixed_sets(table)[0]
    requirements = derive(table, best, best, program=program)
    profiles = [resolve_hand(h) for h in (hands.values() if isinstance(hands, Mapping) else hands)]
    answers: tuple[Feasibility, ...] = ()
    if profiles:
        choices = variants(table, program)
        answers = tuple(fit(choices, p, table.fingers) for p in profiles)
    return Report(table=table, requirements=requirements, feasibility=answers, graph=task_graph(doc))


# ------------------------------------------------------------------ shared wording


def _finger_dict(need: FingerRequirement) -> dict:
    return {"fixed": need.fixed, "dof": need.dof, "plane": need.plane, "force_sensor": need.force_sensor,
            "motion": need.motion, "axes": list(need.axes) if need.axes is not None else None,
            "driven": list(need.driven) if need.driven is not None else None, "max_force": need.max_force,
            "reasons": [_reason_dict(r) for r in need.reasons]}


def _reason_dict(r: Reason) -> dict:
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


def summary(rep: Report) -> str:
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
