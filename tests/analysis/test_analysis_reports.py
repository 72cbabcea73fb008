"""Golden reports and graphs of the towel and cap tasks; the HTML report's structure.

Golden files live in tests/golden/report/; PRIMDSL_UPDATE_GOLDEN=1 rewrites them (review
the diff like code).
"""
from __future__ import annotations

import json
from html.parser import HTMLParser
from xml.dom import minidom

import pytest

from conftest import GOLDEN, TASKS, golden
from primdsl import api
from primdsl.analysis import report, task_graph, to_dot, to_mermaid, to_svg
from primdsl.hands import load_profiles

REPORTS = GOLDEN / "report"


@pytest.fixture(scope="module")
def towel():
    return report(api.load(TASKS / "towel_picking.prim"), load_profiles())


@pytest.fixture(scope="module")
def cap():
    return report(api.load(TASKS / "childproof_cap.prim"), load_profiles())


@pytest.mark.parametrize("fmt", ["text", "md", "json"])
def test_golden_towel_report(towel, fmt: str) -> None:
    golden(REPORTS / f"towel_picking.{ 'txt' if fmt == 'text' else fmt}", towel.render(fmt))


@pytest.mark.parametrize("fmt", ["dot", "mermaid"])
def test_golden_towel_graph(fmt: str) -> None:
    # a frozen copy of the towel task: the graph shows steps' timeouts, which change often
    doc = api.load(REPORTS / "towel_graph.prim")
    assert doc.ok, doc.render()
    graph = task_graph(doc)
    golden(REPORTS / f"towel_picking.{fmt}", to_dot(graph) if fmt == "dot" else to_mermaid(graph))


def test_text_fits_a_terminal(towel, cap) -> None:
    for rep in (towel, cap):
        assert max(len(line) for line in rep.to_text().splitlines()) <= 88


def test_json_has_the_stable_keys(towel) -> None:
    data = json.loads(towel.to_json())
    assert {"task", "table", "constraint_states", "requirements", "feasibility"} <= set(data)
    assert set(data["requirements"]) >= {"independent_fingers", "fingers"}
    for need in data["requirements"]["fingers"].values():
        assert {"fixed", "dof", "plane", "force_sensor", "reasons"} <= set(need)
    for answer in data["feasibility"]:
        assert {"hand", "feasible", "mapping", "unmet"} <= set(answer)
        assert (answer["mapping"] is None) is (not answer["feasible"])


class _Structure(HTMLParser):
    VOID = {"meta", "br", "link", "img", "input", "hr", "path", "rect", "circle", "polygon"}

    def __init__(self) -> None:
        super().__init__()
        self.stack: list[str] = []
        self.seen: dict[str, int] = {}
        self.colspans: list[str] = []
        self.text: list[str] = []

    def handle_starttag(self, tag, attrs):
        self.seen[tag] = self.seen.get(tag, 0) + 1
        if tag == "td" and dict(attrs).get("colspan", "1") != "1" and dict(attrs).get("class") != "unmet":
            self.colspans.append(dict(attrs)["colspan"])
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):
        self.seen[tag] = self.seen.get(tag, 0) + 1

    def handle_endtag(self, tag):
        if tag in self.VOID:
            return
        assert self.stack and self.stack[-1] == tag, f"</{tag}> closes <{self.stack[-1] if self.stack else None}>"
        self.stack.pop()

    def handle_data(self, data):
        self.text.append(data)


def test_html_report_is_one_self_contained_file(towel) -> None:
    html = towel.to_html()
    parser = _Structure()
    parser.feed(html)
    parser.close()
    assert parser.stack == []
    assert parser.seen["table"] == 2 and parser.seen["svg"] == 1 and "script" not in parser.seen
    assert parser.colspans == ["2", "2"]  # Grasp12 spans fingers 1 and 2 in AS. E and F
    assert "src=" not in html and "href=" not in html  # nothing to fetch
    text = " ".join(parser.text)
    for needle in ("Table I", "Press1", "Search3", "Insert2", "Grasp12", "Independent fingers: 2",
                   "f1: fixed to the palm (0 DOF), force sensor", "f2: 2 DOF in the x-z plane, force sensor",
                   "Press can be realised by arm motion", "yaskawa_4f", "franka_hand", "stack_not_found"):
        assert needle in text, needle
    feasibility = html.split("<h2>Feasibility</h2>")[1].split("</table>")[0]
    rows = feasibility.count("<tr>") + feasibility.count("<tr class='has-unmet'>") - 1
    assert rows == len(load_profiles())


def test_svg_is_well_formed_and_inside_its_view_box() -> None:
    for name in ("towel_picking", "childproof_cap", "lighter"):
        svg = to_svg(task_graph(api.load(TASKS / f"{name}.prim")), "builtin")  # dot translates its coordinates
        root = minidom.parseString(svg).documentElement
        _, _, width, height = map(float, root.getAttribute("viewBox").split())
        for tag in ("rect", "polygon"):
            for el in root.getElementsByTagName(tag):
                if tag == "rect":
                    xs = [float(el.getAttribute("x")), float(el.getAttribute("x")) + float(el.getAttribute("width"))]
                    ys = [float(el.getAttribute("y")), float(el.getAttribute("y")) + float(el.getAttribute("height"))]
                else:
                    pts = [tuple(map(float, p.split(","))) for p in el.getAttribute("points").split()]
                    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
                assert 0 <= min(xs) and max(xs) <= width and 0 <= min(ys) and max(ys) <= height, name
        labels = [t.firstChild.data for t in root.getElementsByTagName("text") if t.firstChild
                  and t.firstChild.nodeType == t.TEXT_NODE]
        assert all(s in labels for s in ["A", "F"]) if name == "towel_picking" else labels
