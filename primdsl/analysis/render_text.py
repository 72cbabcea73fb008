"""The text (terminal) and Markdown forms of a `Report`.

Text: every line fits `width` columns (88 by default): tables shrink their widest column
and wrap its cells, prose is wrapped with a hanging indent. A primitive action taken by
several fingers spans their columns in Table I when the fingers sit side by side and do the
same actions (Grasp12 across f1 and f2, as the paper sets it).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import textwrap

from .constraints import WORDS
from .wording import describe, grouped, summary, unmet_by

if TYPE_CHECKING:  # pragma: no cover
    from .reports import Report
from .table import Row, TableOne

Cell = tuple[str, int]  # text, columns spanned


# ------------------------------------------------------------------ a text grid with spans


def grid(header: list[str], rows: list[list[Cell]], width: int = 88) -> list[str]:
    """A boxed table no wider than `width` (when its columns can shrink to 6 characters).

    Columns shrink first down to their longest word (cells wrap between words), then below.
    """
    n = len(header)
    w = [len(h) for h in header]
    for row in rows:
        col = 0
        for text, span in row:
            if span == 1:
                w[col] = max(w[col], max(map(len, text.split("\n"))))
            col += span
    for row in rows:
        col = 0
        for text, span in row:
            if span > 1:
                have = sum(w[col:col + span]) + 3 * (span - 1)
                need = max(map(len, text.split("\n")))
                if need > have:
                    w[col + span - 1] += need - have
            col += span
    least = [max(len(word) for word in h.split()) if h.split() else 1 for h in header]
    for row in rows:
        col = 0
        for text, span in row:
            if span == 1:
                least[col] = max([least[col], *(len(word) for word in text.split())])
            col += span
    while sum(w) + 3 * n + 1 > width:  # shrink where words need not break, then anywhere
        slack = [x - m for x, m in zip(w, least)]
        if max(slack) > 0:
            w[slack.index(max(slack))] -= 1
        elif max(w) > 6:
            w[w.index(max(w))] -= 1
        else:
            break
    rule = "+" + "+".join("-" * (x + 2) for x in w) + "+"

    def render(cells: list[Cell], center: bool = False) -> list[str]:
        col, blocks = 0, []
        for text, span in cells:
            cw = sum(w[col:col + span]) + 3 * (span - 1)
            lines = [piece for part in text.split("\n")
                     for piece in (textwrap.wrap(part, cw, break_on_hyphens=False) or [""])]
            blocks.append((lines, cw, span > 1 or center))
            col += span
        height = max(len(b[0]) for b in blocks)
        out = []
        for i in range(height):
            parts = []
            for lines, cw, mid in blocks:
                s = lines[i] if i < len(lines) else ""
                parts.append(s.center(cw) if mid else s.ljust(cw))
            out.append("| " + " | ".join(parts) + " |")
        return out

    out = [rule, *render([(h, 1) for h in header]), rule.replace("-", "=")]
    for row in rows:
        out += render(row)
    out.append(rule)
    return out


def table_cells(row: Row, fingers: tuple[str, ...], empty: str = "none") -> list[Cell]:
    """Cells of one Table I row: equal neighbouring cells of shared actions merge into one."""
    cells: list[Cell] = []
    i = 0
    while i < len(fingers):
        labels = row.cells[fingers[i]]
        j = i + 1
        while (labels and j < len(fingers) and row.cells[fingers[j]] == labels
               and _shared(row, fingers[i], fingers[j], labels)):
            j += 1
        cells.append((", ".join(labels) if labels else empty, j - i))
        i = j
    return cells


def _shared(row: Row, a: str, b: str, labels: tuple[str, ...]) -> bool:
    """Whether every action behind `labels` is taken by both fingers a and b."""
    return all(any(u.action.label == label and a in u.action.actors and b in u.action.actors for u in row.uses)
               for label in labels)


def _wrap(text: str, width: int, indent: str = "", hang: str = "    ") -> list[str]:
    """`text` wrapped to `width`: a bulleted indent ('    - ') hangs under the text after the
    bullet, a blank one indents further lines by `hang`."""
    sub = " " * len(indent) + ("" if indent.strip() else hang)
    return textwrap.wrap(text, width, initial_indent=indent, subsequent_indent=sub,
                         break_on_hyphens=False, break_long_words=False) or [indent]


def table_rows(table: TableOne) -> list[list[Cell]]:
    return [[(r.state, 1), *table_cells(r, table.fingers), (f"State {r.constraint}" if r.constraint else "-", 1)]
            for r in table.rows]


# ------------------------------------------------------------------ text


def text_report(rep: "Report", width: int = 88) -> str:
    t = rep.table
    out = [*_wrap(f"{t.task}: {t.description}" if t.description else t.task, width, "", "  "), ""]
    out.append("Table I. Primitive actions assigned to the fingers in each action state")
    rows = table_rows(t)
    table = grid(["state", *(f"finger {f}" for f in t.fingers), "constraint"], rows, width)
    head = next(i for i, line in enumerate(table) if line.startswith("+="))
    if head > 2 or any(len(line) > width for line in table):  # the headers wrap: shorter ones
        table = grid(["state", *t.fingers, "obj"], rows, width)
    out += table
    out.append("")
    out.append("Object constraint states (Sec. III.A):")
    for key in ("A", "B", "C"):
        states = [r.state for r in t.rows if r.constraint == key]
        if states:
            out += _wrap(f"State {key}, {WORDS[key]}: {', '.join(states)}", width, "  ")
    multi = [r for r in t.rows if r.alternatives > 1]
    if multi:
        out.append("")
        out.append("Alternatives used (or):")
        for r in multi:
            out += _wrap(f"{r.state}: {r.alternative + 1} of {r.alternatives}, {r.form}: {r.why}", width, "  ")  # type: ignore[operator]
    out.append("")
    out += _requirements_text(rep, width)
    if rep.feasibility:
        out.append("")
        out += _feasibility_text(rep, width)
    return "\n".join(line.rstrip() for line in out) + "\n"


def _requirements_text(rep: "Report", width: int) -> list[str]:
    req = rep.requirements
    out = ["Hand specification (Sec. V, Fig. 6)"]
    out.append(f"  independent fingers: {req.independent_fingers}")
    for _, line in grouped(r for r in req.reasons if r.requirement == "independent"):
        out += _wrap(line, width, "    - ")
    if req.independent_pairs:
        out += _wrap("must move independently of each other: "
                     + ", ".join(f"{a} and {b}" for a, b in req.independent_pairs), width, "    ")
    if req.arm:
        out.append("  an arm: the program moves the hand")
        for _, line in grouped(r for r in req.reasons if r.requirement == "arm"):
            out += _wrap(line, width, "    - ")
    for name, need in req.fingers.items():
        out.append(f"  {name}: {describe(need)}")
        for requirement, line in grouped(need.reasons):
            label = {"fixed": "fixed", "moving": "moves", "dof": "DOF", "force_sensor": "sensor",
                     "force": "force"}.get(requirement or "", "")
            out += _wrap(f"{label}: {line}" if label else line, width, "    - ")
    out.append("")
    out += _wrap(summary(rep), width, "", "  ")
    return out


def _feasibility_text(rep: "Report", width: int) -> list[str]:
    fingers = rep.table.fingers
    rows: list[list[Cell]] = []
    for f in rep.feasibility:
        mapping = f.mapping or f.near_miss
        where = ", ".join(f"{k}->{v}" for k, v in mapping.items()) if mapping else "-"
        rows.append([(f.hand, 1), ("yes" if f.feasible else "no", 1), (where if f.feasible else f"({where})", 1)])
    out = [f"Feasibility on {len(rep.feasibility)} hand{'s' if len(rep.feasibility) != 1 else ''}"]
    out += grid(["hand", "feasible", f"mapping ({', '.join(fingers)}); (near miss)"], rows, width)
    for f in rep.feasibility:
        if f.feasible and not f.notes:
            continue
        out.append(f"  {f.hand}:")
        for note in f.notes:
            out += _wrap(note, width, "    ")
        for text in f.unmet:
            out += _wrap(text, width, "    - ")
        for text in f.suggestions:
            out += _wrap(f"would fit: {text}", width, "    + ")
    return out


# ------------------------------------------------------------------ Markdown


def _md(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", "<br>")


def markdown_report(rep: "Report") -> str:
    t = rep.table
    req = rep.requirements
    out = [f"# Hand analysis: {t.task}", ""]
    if t.description:
        out += [t.description, ""]
    out += ["## Table I: primitive actions assigned to the fingers", ""]
    out.append("| state | " + " | ".join(f"finger {f}" for f in t.fingers) + " | object constraint |")
    out.append("| --- | " + " | ".join("---" for _ in t.fingers) + " | --- |")
    for r in t.rows:
        cells = []
        for text, span in table_cells(r, t.fingers):
            cells += [f"{text} ({'+'.join(t.fingers[len(cells):len(cells) + span])})" if span > 1 else text] * span
        constraint = f"State {r.constraint}" if r.constraint else "-"
        out.append(f"| {r.state} | " + " | ".join(_md(c) for c in cells) + f" | {constraint} |")
    out.append("")
    multi = [r for r in t.rows if r.alternatives > 1]
    if multi:
        out += ["Alternatives used:", ""]
        out += [f"- **{r.state}**: {r.alternative + 1} of {r.alternatives}, `{r.form}`: {_md(r.why)}" for r in multi]  # type: ignore[operator]
        out.append("")
    out += ["## Object constraint states (Sec. III.A)", ""]
    for key in ("A", "B", "C"):
        states = [r.state for r in t.rows if r.constraint == key]
        if states:
            out.append(f"- State {key}, {WORDS[key]}: {', '.join(states)}")
    out += ["", "## Hand specification (Sec. V, Fig. 6)", ""]
    out.append(f"- **independent fingers: {req.independent_fingers}**")
    for _, line in grouped(r for r in req.reasons if r.requirement == "independent"):
        out.append(f"  - {_md(line)}")
    if req.independent_pairs:
        out.append("- must move independently of each other: " + ", ".join(f"{a} and {b}" for a, b in req.independent_pairs))
    if req.arm:
        out.append("- **an arm**: the program moves the hand")
        for _, line in grouped(r for r in req.reasons if r.requirement == "arm"):
            out.append(f"  - {_md(line)}")
    for name, need in req.fingers.items():
        out.append(f"- **{name}: {describe(need)}**")
        for _, line in grouped(need.reasons):
            out.append(f"  - {_md(line)}")
    out += ["", summary(rep), ""]
    if rep.feasibility:
        out += _feasibility_md(rep)
    return "\n".join(out).rstrip("\n") + "\n"


def _feasibility_md(rep: "Report") -> list[str]:
    fingers = rep.table.fingers
    out = ["## Feasibility", "", "| hand | feasible | " + " | ".join(fingers) + " | unmet |",
           "| --- | --- | " + " | ".join("---" for _ in fingers) + " | --- |"]
    for f in rep.feasibility:
        mapping = f.mapping or f.near_miss or {}
        by = unmet_by(f, fingers)
        cells = [(mapping.get(n, "-") + ("" if not by[n] else " ✗")) for n in fingers]
        unmet = "<br>".join(_md(u) for u in f.unmet) or "; ".join(_md(x) for x in f.notes)
        out.append(f"| {f.hand} | {'yes' if f.feasible else 'no'} | " + " | ".join(cells) + f" | {unmet} |")
    suggestions = [(f.hand, s) for f in rep.feasibility for s in f.suggestions]
    if suggestions:
        out += ["", "What would make a hand fit:", ""]
        out += [f"- {hand}: {_md(s)}" for hand, s in suggestions]
    out.append("")
    return out
