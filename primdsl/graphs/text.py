"""DOT and Mermaid text of a `Graph`; every label is quoted, so any text is safe in them."""
from __future__ import annotations

from .structure import Graph, edge_text


# ------------------------------------------------------------------ DOT


def _dot(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def to_dot(g: Graph) -> str:
    """Graphviz DOT text of a graph (states rounded boxes, the goal doubled, failures octagons)."""
    out = [f"digraph {_dot(g.name)} {{", f"  label={_dot(g.title)};", "  labelloc=t;", "  rankdir=TB;",
           '  node [shape=box, style=rounded, fontname="Helvetica"];', '  edge [fontname="Helvetica", fontsize=10];']
    for n in g.nodes:
        if n.kind == "start":
            out.append(f"  {_dot(n.id)} [shape=point, width=0.15];")
            continue
        label = n.label + (f"\n{n.detail}" if n.detail else "")
        attrs = [f"label={_dot(label)}"]
        if n.tooltip:
            attrs.append(f"tooltip={_dot(n.tooltip)}")
        if n.kind == "failure":
            attrs += ["shape=octagon", "style=solid", "color=firebrick", "fontcolor=firebrick"]
        elif n.goal:
            attrs.append("peripheries=2")
        out.append(f"  {_dot(n.id)} [{', '.join(attrs)}];")
    for e in g.edges:
        attrs = []
        text = edge_text(e)
        if text:
            attrs.append(f"label={_dot(text)}")
        if e.kind == "failure":
            attrs += ["style=dashed", "color=firebrick", "fontcolor=firebrick"]
        elif e.kind == "guard":
            attrs.append("style=dashed")
        out.append(f"  {_dot(e.source)} -> {_dot(e.target)}" + (f" [{', '.join(attrs)}]" if attrs else "") + ";")
    out.append("}")
    return "\n".join(out) + "\n"


# ------------------------------------------------------------------ Mermaid


def _mermaid_id(node_id: str, ids: dict[str, str]) -> str:
    if node_id not in ids:
        clean = "".join(ch if ch.isalnum() or ch == "_" else "_" for ch in node_id)
        candidate = f"n_{clean}"
        while candidate in ids.values():
            candidate += "_"
        ids[node_id] = candidate
    return ids[node_id]


def _mermaid_text(text: str) -> str:
    escaped = (text.replace("&", "#amp;").replace('"', "#quot;").replace("<", "#lt;").replace(">", "#gt;")
               .replace("|", "#124;"))
    return '"' + escaped.replace("\n", "<br/>") + '"'


def to_mermaid(g: Graph) -> str:
    """Mermaid flowchart text of a graph."""
    ids: dict[str, str] = {}
    out = ["---", f"title: {_mermaid_text(g.title)}", "---", "flowchart TD"]
    for n in g.nodes:
        nid = _mermaid_id(n.id, ids)
        if n.kind == "start":
            out.append(f'  {nid}((" "))')
        elif n.kind == "failure":
            out.append(f"  {nid}{{{{{_mermaid_text(n.label)}}}}}")
        else:
            label = _mermaid_text(n.label + (f"\n{n.detail}" if n.detail else ""))
            out.append(f"  {nid}([{label}])" if n.goal else f"  {nid}({label})")
    for e in g.edges:
        arrow = "-.->" if e.kind in ("failure", "guard") else "-->"
        text = edge_text(e)
        label = f"|{_mermaid_text(text)}|" if text else ""
        out.append(f"  {_mermaid_id(e.source, ids)} {arrow}{label} {_mermaid_id(e.target, ids)}")
    failures = [ids[n.id] for n in g.nodes if n.kind == "failure"]
    if failures:
        out.append("  classDef failure stroke:#b22222,color:#b22222")
        out.append(f"  class {','.join(failures)} failure")
    return "\n".join(out) + "\n"
