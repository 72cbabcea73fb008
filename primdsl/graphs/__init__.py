"""Graphs as data (`structure`) and their drawings: DOT and Mermaid text (`text`), SVG (`svg`)."""
from __future__ import annotations

from .structure import START, TIMEOUT, Edge, Graph, Node, edge_text, merge_edges
from .svg import to_svg
from .text import to_dot, to_mermaid

__all__ = ["START", "TIMEOUT", "Edge", "Graph", "Node", "edge_text", "merge_edges", "to_dot", "to_mermaid", "to_svg"]
