"""The state graph: what `task_graph` builds, and that the writers take any `Graph` safely."""
from __future__ import annotations

from xml.dom import minidom

from conftest import GOLDEN, TASKS
from primdsl import api
from primdsl.analysis import Edge, Graph, Node, task_graph, to_dot, to_mermaid, to_svg
from primdsl.graphs import START


def test_the_towel_graph_is_fig3_with_failures() -> None:
    g = task_graph(api.load(GOLDEN / "report" / "towel_graph.prim"))  # frozen: labels change in tasks/
    states = [n.id for n in g.nodes if n.kind == "state"]
    assert states == list("ABCDEF")
    assert g.node("F").goal and not g.node("A").goal
    assert g.node("C").detail == "Press1(f1), Support2(env)/Search3(f2)"
    chain = [(e.source, e.target) for e in g.edges if e.kind == "transition"]
    assert chain == [("A", "B"), ("B", "C"), ("C", "D"), ("D", "E"), ("E", "F")]
    assert next(e for e in g.edges if e.source == START).target == "A"
    a_b = next(e for e in g.edges if (e.source, e.target) == ("A", "B"))
    assert a_b.label == "A.4: touch task face 1 with finger 1"
    gap = next(e for e in g.edges if e.target == "gap_missed")
    assert gap.kind == "failure" and gap.label == "when not Search3.found; timeout 10 s"  # two guards, one edge
    ids = [n.id for n in g.nodes]
    assert len(ids) == len(set(ids))
    assert all(e.source in ids and e.target in ids for e in g.edges)


def test_the_cap_graph_has_its_bounded_loop() -> None:
    doc = api.load(TASKS / "childproof_cap.prim")
    bound = next(t.bound for t in doc.task.transitions if (t.source, t.target) == ("test_free", "regrasp"))
    g = task_graph(doc)
    loop = next(e for e in g.edges if (e.source, e.target) == ("test_free", "regrasp"))
    assert bound and loop.bound == bound and "when abs(f_rise) >= f_free" in loop.label
    assert all(f"at most {bound}" in text for text in (to_dot(g), to_mermaid(g), to_svg(g)))


def test_a_timeout_without_a_target_goes_to_the_timeout_failure() -> None:
    text = ('task t\nfinger f1\nface 1 normal (0, 0, 1)\nstate A {\n    Press1(f1)\n    timeout 2 s\n}\n'
            'transition A -> B\nstate B {\n    Press1(f1)\n}\n')
    doc = api.loads(text)
    assert doc.ok, doc.render()
    g = task_graph(doc)
    assert g.node("timeout").kind == "failure"
    assert any(e.target == "timeout" and e.label == "timeout 2 s" for e in g.edges)


def test_writers_quote_any_text() -> None:
    nasty = 'say "hi" | <b>&</b> \\ end'
    g = Graph(name='g "1"', title=nasty, nodes=(
        Node(id=START, label="", kind="start"),
        Node(id="end", label=nasty, detail="x/y, z", tooltip=nasty),
        Node(id="a-b", label="a-b", kind="failure"),
    ), edges=(Edge(source=START, target="end", kind="start"),
              Edge(source="end", target="end", label=nasty, bound=3),
              Edge(source="end", target="a-b", label=nasty, kind="failure")))
    dot = to_dot(g)
    assert '\\"hi\\"' in dot and "\\\\ end" in dot
    mermaid = to_mermaid(g)
    assert "#quot;hi#quot;" in mermaid and "#124;" in mermaid and "#lt;b#gt;" in mermaid
    assert " end" not in [line.split("(")[0] for line in mermaid.splitlines()]  # node ids are prefixed
    assert "n_a_b" in mermaid
    svg = to_svg(g)
    minidom.parseString(svg)  # well-formed: every text escaped
    assert "&quot;hi&quot;" in svg or "\"hi\"" not in svg.split("<title>")[1]
