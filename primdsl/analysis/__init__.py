"""The hand analysis: Table I, constraint states, hand requirements, feasibility, reports.

`table_one`, `constraint_states`, `requirements`, `feasibility`, `feasibility_all`,
`hand_mapping`, `report`, `task_graph` (with `to_dot`, `to_mermaid`, `to_svg`) and
`choose_alternative`; those that take a document take a checked `Document` (a document with
errors raises `CheckError`). Their signatures: docs/analysis.md, "API".
Modules are named apart from the functions (`derivation`, `matching`, `reports`), so
importing a module never hides a function. Names load on first use, so importing this
package costs nothing; the report path never imports mujoco, numpy or matplotlib.
"""
from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

_WHERE = {
    "table_one": "table", "TableOne": "table", "Row": "table", "Use": "table",
    "constraint_states": "table",
    "requirements": "derivation", "fixed_sets": "derivation", "derive": "derivation",
    "feasibility": "matching", "feasibility_all": "matching", "hand_mapping": "matching",
    "HandMapping": "matching", "resolve_hand": "matching",
    "report": "reports", "Report": "reports",
    "task_graph": "state_graph",
    # shared pieces from the layers below, re-exported
    "Graph": "primdsl.graphs.structure", "Node": "primdsl.graphs.structure", "Edge": "primdsl.graphs.structure",
    "to_dot": "primdsl.graphs.text", "to_mermaid": "primdsl.graphs.text", "to_svg": "primdsl.graphs.svg",
    "choose_alternative": "primdsl.passes.choice",
    "Reason": "model", "FingerRequirement": "model", "HandRequirements": "model", "Feasibility": "model",
}

__all__ = sorted(_WHERE)

if TYPE_CHECKING:  # pragma: no cover
    from ..passes.choice import choose_alternative
    from .derivation import derive, fixed_sets, requirements
    from .matching import HandMapping, feasibility, feasibility_all, hand_mapping, resolve_hand
    from ..graphs import Edge, Graph, Node, to_dot, to_mermaid, to_svg
    from .results import Feasibility, FingerRequirement, HandRequirements, Reason
    from .reports import Report, report
    from .state_graph import task_graph
    from .table import Row, TableOne, Use, constraint_states, table_one


def __getattr__(name: str) -> Any:
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'primdsl.analysis' has no attribute {name!r}")
    value = getattr(import_module(module if "." in module else f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_WHERE))
