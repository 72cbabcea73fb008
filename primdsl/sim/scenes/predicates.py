"""The predicate language of scene files: ``success`` and ``[[failure]] when``.

``rise(B)``, ``moved(B)``, ``rotation(B)``, ``tilt(B)``, ``position(B).x|y|z`` and
``joint(J)`` compared with a quantity of their kind; ``contact(A, B)``; ``P for D`` (held
for the last D of the trial), ``ever(P)``; ``not``, ``and``, ``or`` and parentheses.
`parse_predicate` gives the tree (the dataclasses below) and every problem with its
column in the text; names are checked against the scene's bodies, fingers and joints.
docs/scenes.md describes the language. Lark is the only import.
"""
from __future__ import annotations

from typing import Any

from primdsl.records import record
from primdsl import units as U
from primdsl.diagnostics import did_you_mean

#: measures of the predicate language: name -> dimension of the value
MEASURES = {"rise": U.LENGTH, "moved": U.LENGTH, "rotation": U.ANGLE, "tilt": U.ANGLE, "position": U.LENGTH,
            "joint": None}


# ---------------------------------------------------------------------- predicates
@record(kw_only=False)
class Measure:
    fn: str  # rise, moved, rotation, position, joint
    name: str
    axis: str | None = None
    col: int = 0


@record(kw_only=False)
class Compare:
    measure: Measure
    op: str
    value: float  # SI


@record(kw_only=False)
class Contact:
    a: str
    b: str


@record(kw_only=False)
class Not:
    item: Any


@record(kw_only=False)
class All:
    items: tuple[Any, ...]


@record(kw_only=False)
class AnyOf:
    items: tuple[Any, ...]


@record(kw_only=False)
class Held:
    item: Any
    duration: float  # s


@record(kw_only=False)
class Ever:
    item: Any


_PRED_GRAMMAR = r"""
?start: disj
?disj: conj ("or" conj)*
?conj: neg ("and" neg)*
?neg: "not" neg -> not_
    | held
?held: primary
     | primary "for" quantity -> held
?primary: compare
        | "contact" "(" NAME "," NAME ")" -> contact
        | "ever" "(" disj ")" -> ever
        | "(" disj ")"
compare: measure CMP quantity
measure: NAME "(" NAME ")" ("." NAME)?
quantity: NUMBER UNIT?
CMP: "<=" | ">=" | "<" | ">"
NUMBER: /[-+]?(\d+(\.\d+)?|\.\d+)([eE][-+]?\d+)?/
UNIT: /[A-Za-z][A-Za-z0-9*\/^]*/
NAME: /[A-Za-z_][A-Za-z0-9_.]*/
%ignore /\s+/
"""
_parser = None


def _lark():
    global _parser
    if _parser is None:
        from lark import Lark

        _parser = Lark(_PRED_GRAMMAR, parser="lalr", propagate_positions=True, maybe_placeholders=False)
    return _parser


def parse_predicate(text: str, known: dict[str, list[str]]) -> tuple[Any, list[tuple[int, int, str, str]]]:
    """(tree, problems): problems are (column in the text, length, code, message)."""
    from lark import Token, Tree
    from lark.exceptions import UnexpectedInput

    try:
        tree = _lark().parse(text)
    except UnexpectedInput as exc:
        col = max(getattr(exc, "column", 1) - 1, 0)
        tok = getattr(exc, "token", None)
        got = f"'{tok}'" if tok is not None and str(tok) else "the end"
        return None, [_err("C008", col, max(1, len(str(tok or " "))),
                       f"cannot read the predicate at {got}: expected a measure such as rise(box) > 20 mm, "
                       "contact(a, b), not, and, or, ever(...), 'for 0.5 s' or parentheses")]
    problems: list[tuple[int, int, str, str]] = []
    bodies = set(known.get("bodies", ())) | set(known.get("fingers", ()))
    joints = set(known.get("joints", ()))

    def name_ok(tok: Token, pool: set[str], what: str) -> None:
        if str(tok) not in pool:
            problems.append((tok.start_pos, len(tok), "C006",
                             f"'{tok}' is not {what} of this scene{did_you_mean(str(tok), sorted(pool))}"))

    def quantity(t: Tree, dim: U.Dim | None) -> float:
        num = t.children[0]
        unit = t.children[1] if len(t.children) > 1 else None
        val = float(num)
        if dim is None:
            return val
        if unit is None:
            if dim != U.NONE:
                problems.append(_err("C005", num.start_pos, len(num), f"'{num}' needs a unit: {U.describe(dim)}"))
            return val
        try:
            u = U.parse_unit(str(unit))
        except U.UnitError as exc:
            problems.append(_err("C005", unit.start_pos, len(unit), str(exc)))
            return val
        if u.dim != dim:
            problems.append((unit.start_pos, len(unit), "C005",
                             f"'{num} {unit}' is {U.describe(u.dim)}; {U.describe(dim)} is expected here"))
        return val * u.scale

    def build(t: Any) -> Any:
        d = t.data
        if d == "disj":
            return AnyOf(tuple(build(x) for x in t.children))
        if d == "conj":
            return All(tuple(build(x) for x in t.children))
        if d == "not_":
            return Not(build(t.children[0]))
        if d == "held":
            return Held(build(t.children[0]), quantity(t.children[1], U.TIME))
        if d == "ever":
            return Ever(build(t.children[0]))
        if d == "contact":
            a, b = t.children
            name_ok(a, bodies, "a body or finger")
            name_ok(b, bodies, "a body or finger")
            return Contact(str(a), str(b))
        if d == "compare":
            m, op, q = t.children
            fn, arg = m.children[0], m.children[1]
            axis = m.children[2] if len(m.children) > 2 else None
            dim: U.Dim | None = None
            if str(fn) not in MEASURES:
                problems.append(_err("C008", fn.start_pos, len(fn), f"unknown measure '{fn}'{did_you_mean(str(fn), MEASURES)}; "
                                 f"measures: {', '.join(MEASURES)}"))
            elif str(fn) == "joint":
                name_ok(arg, joints, "a joint")
                dim = None
            else:
                name_ok(arg, bodies, "a body or finger")
                dim = MEASURES[str(fn)]
            if str(fn) == "position":
                if axis is None or str(axis) not in ("x", "y", "z"):
                    problems.append((m.meta.end_pos - 1 if axis is None else axis.start_pos, 1, "C008",
                                     "position(B) needs .x, .y or .z"))
            elif axis is not None:
                problems.append(_err("C008", axis.start_pos - 1, len(axis) + 1, f"{fn}(B) takes no .{axis}"))
            val = quantity(q, dim) if dim is not None else _joint_value(q, problems)
            return Compare(Measure(str(fn), str(arg), str(axis) if axis is not None else None, fn.start_pos), str(op), val)
        raise AssertionError(d)  # pragma: no cover

    out = build(tree)
    return out, problems


def _err(code: str, col: int, length: int, message: str) -> tuple[int, int, str, str]:
    """A problem of a predicate: (column in its text, length, code, message)."""
    return (col, length, code, message)


def _joint_value(q: Any, problems: list) -> float:
    """A joint's value: an angle (hinge) or a length (slide); which it must be is checked
    when the scene is built (the joint's type may come from MJCF)."""
    num = q.children[0]
    unit = q.children[1] if len(q.children) > 1 else None
    if unit is None:
        problems.append(_err("C005", num.start_pos, len(num), f"'{num}' needs a unit: an angle (deg) or a length (mm)"))
        return float(num)
    try:
        u = U.parse_unit(str(unit))
    except U.UnitError as exc:
        problems.append(_err("C005", unit.start_pos, len(unit), str(exc)))
        return float(num)
    if u.dim not in (U.ANGLE, U.LENGTH):
        problems.append(_err("C005", unit.start_pos, len(unit), f"a joint's value is an angle or a length, not {U.describe(u.dim)}"))
    return float(num) * u.scale


def walk(tree: Any):
    """Every node of a predicate tree, depth first."""
    yield tree
    for attr in ("item",):
        sub = getattr(tree, attr, None)
        if sub is not None:
            yield from walk(sub)
    for sub in getattr(tree, "items", ()) or ():
        yield from walk(sub)
