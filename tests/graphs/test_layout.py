"""Every shipped task's graph and program graph (and the README tutorial's sheet task),
drawn by the built-in layout and, where Graphviz's dot is installed, by dot: no two labels
overlap, none is cut by the canvas, no edge runs through a node or another edge's label,
every failure edge's label is right under its source (svgcheck.py says how each is checked)."""
from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from primdsl import api
from primdsl.analysis import task_graph
from primdsl.graphs.structure import Edge, Graph, Node, failures_per_source
from primdsl.graphs.svg import to_svg
from primdsl.lower.printer import program_graph
from svgcheck import problems

ROOT = Path(__file__).resolve().parents[2]
LAYOUTS = ["builtin", pytest.param("dot", marks=pytest.mark.skipif(shutil.which("dot") is None,
                                                                   reason="Graphviz's dot is not installed"))]


def _documents():
    docs = [(p.stem, api.load(p)) for p in sorted((ROOT / "tasks").glob("*.prim"))]
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    sheet = next(b for b in re.findall(r"```prim\n(.*?)```", readme, re.S) if b.startswith("task sheet"))
    return docs + [("readme_sheet", api.loads(sheet, "sheet.prim"))]


DOCS = _documents()


@pytest.mark.parametrize("layout", LAYOUTS)
def test_graphs_without_collisions(layout):
    found = {}
    for name, doc in DOCS:
        program, _ = api.compile(doc)
        for kind, g in (("task", task_graph(doc)), ("program", program_graph(program))):
            svg = to_svg(g, layout)
            if layout == "dot":
                assert 'class="graph"' in svg  # dot drew it, not the fallback
            ps = problems(svg, failures_per_source(g))
            if ps:
                found[f"{name} {kind}"] = ps[:5]
    assert not found, found


def test_the_check_finds_collisions():
    # two labels on one spot, an edge through a node, text past the canvas
    svg = """<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 200 200" font-size="12">
    <g class="node" id="n0"><rect x="10" y="10" width="60" height="20"/><text x="40" y="24" text-anchor="middle">a</text></g>
    <g class="node" id="n1"><rect x="10" y="80" width="60" height="20"/><text x="40" y="94" text-anchor="middle">b</text></g>
    <g class="node" id="n2"><rect x="10" y="150" width="60" height="20"/><text x="40" y="164" text-anchor="middle">c</text></g>
    <g class="edge" id="e0"><path fill="none" d="M40,30 L40,150"/><text x="100" y="60" font-size="10">timeout 5 s</text></g>
    <g class="edge" id="e1"><path fill="none" d="M70,90 C120,90 120,160 70,160"/><text x="104" y="61" font-size="10">timeout 2 s and more</text></g>
    </svg>"""
    g = Graph(name="t", title="", nodes=(Node(id="a", label="a"), Node(id="b", label="b"), Node(id="c", label="c")),
              edges=(Edge(source="a", target="c", label="timeout 5 s", kind="failure"),
                     Edge(source="b", target="c", label="timeout 2 s and more")))
    ps = problems(svg, g)
    assert any("overlap" in p for p in ps), ps
    assert any("runs through node b" in p for p in ps), ps
    assert any("cut by the canvas" in p for p in ps), ps


def test_a_failure_label_sits_at_its_source_even_with_many_sources():
    # three states time out into one failure: each of the three labels is drawn under its own state
    states = [Node(id=s, label=s) for s in ("one", "two", "three")]
    g = Graph(name="t", title="three timeouts", nodes=(*states, Node(id="failed", label="failed", kind="failure")),
              edges=(Edge(source="one", target="two"), Edge(source="two", target="three"),
                     *(Edge(source=s.id, target="failed", label=f"timeout {k} s", kind="failure")
                       for k, s in enumerate(states, 1))))
    for layout in ["builtin"] + (["dot"] if shutil.which("dot") else []):
        svg = to_svg(g, layout)
        assert problems(svg, failures_per_source(g)) == [], layout
        assert svg.count(">failed<") == 3 or svg.count("failed</text>") == 3, layout
