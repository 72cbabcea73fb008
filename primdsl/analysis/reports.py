"""`Report`: Table I, constraint states, requirements and feasibility of one task, in four formats.

`report(doc, hands)` gathers everything `primdsl report` prints; `Report.to_json()` is the
stable JSON (`json.dumps(to_dict())`, the same from the CLI as from the API), `to_text()`
fits a terminal, `to_markdown()` and `to_html()` (one self-contained file with the state
graph as inline SVG) are for documents. Building a report imports neither mujoco, numpy
nor matplotlib. The JSON's keys: docs/analysis.md, "`primdsl report`".
"""
from __future__ import annotations

import json
from typing import Iterable, Mapping

from ..records import record
from ..graphs.structure import Graph
from .results import Feasibility, HandRequirements
from .table import TableOne
from .wording import finger_dict, reason_dict, summary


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
                "fingers": {name: finger_dict(need) for name, need in req.fingers.items()},
                "reasons": [reason_dict(r) for r in req.reasons],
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
    from .state_graph import task_graph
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
