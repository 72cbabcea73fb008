"""Building tasks in Python: small constructors over the IR, typed and checked like text.

`task`, `finger`, `face`, `param`, `state`, `transition`, `setting`, `primitive`, ... build
the same IR the parser makes (docs/api.md, "Build a task in Python", has a worked example).
Expressions of the notation can be given as text (parsed by the grammar) or built with
`action`; quantities as `quantity(0.5, "N")` or text such as "0.5 N" where a value is
expected. A malformed expression raises `CheckError` with the diagnostics.
"""
from __future__ import annotations

from typing import Iterable, Sequence

from . import ir
from .diagnostics import CheckError
from .source import Source

Value = "ir.Expr | float | int | str | tuple"


def quantity(value: float | Sequence[float], unit: str | None = None) -> ir.Number | ir.Vector:
    """A number with a unit (`quantity(0.5, "N")`) or a per-axis vector (`quantity((0.02, 0.2, 0.2), "N/mm")`)."""
    if isinstance(value, (tuple, list)):
        return ir.Vector(items=tuple(ir.Number(value=float(v)) for v in value), unit=unit)
    return ir.Number(value=float(value), unit=unit)


def _expr(value) -> ir.Expr:
    """IR from a value: an IR node, a number, a (vector) tuple, or text of an expression."""
    if isinstance(value, bool):
        return ir.Bool(value=value)
    if isinstance(value, (int, float)):
        return ir.Number(value=float(value))
    if isinstance(value, (tuple, list)):
        return ir.Vector(items=tuple(_expr(v) for v in value))
    if isinstance(value, str):
        if value in ("+x", "-x", "+y", "-y", "+z", "-z"):
            return ir.Direction(value=value)
        return _parse_value(value)
    return value


def _parse_value(text: str) -> ir.Expr:
    from .loader import load_text

    doc = load_text(f"task value\nparam value = {text}\n", "<value>", check=False)
    if not doc.parsed or not doc.task or not doc.task.params:
        raise CheckError(doc.diagnostics, doc.sources)
    return doc.task.params[0].value


def expression(text: str) -> ir.Isolation:
    """A functional finger isolation form from the notation: 'Press1(f1), Support2(env)/Search3(f2)'."""
    from .syntax import parse_state_arg

    src = Source("<expression>", f"expression: {text}")
    state, diags = parse_state_arg(src)
    if state is None or any(d.is_error for d in diags):
        raise CheckError(diags, {src.path: src})
    return state.isolation


def action(primitive: str, faces: Iterable[int | str], *actors: str) -> ir.PrimitiveAction:
    """`action("Grasp", (1, 2), "f1", "f2")` is Grasp12(f1, f2)."""
    return ir.PrimitiveAction(primitive=primitive, faces=tuple(str(f) for f in faces), actors=tuple(actors))


def finger(name: str, description: str | None = None) -> ir.Finger:
    return ir.Finger(name=name, description=description)


def face(id: int | str, normal: Sequence[float], description: str | None = None) -> ir.Face:
    return ir.Face(id=str(id), description=description, normal=ir.Vector(items=tuple(ir.Number(value=float(v)) for v in normal)))


def param(name: str, value, description: str | None = None) -> ir.Param:
    """`param("f_ref", quantity(0.5, "N"))` or `param("f_ref", "0.5 N")`."""
    return ir.Param(name=name, value=_expr(value), description=description)


def setting(target: str, **values) -> ir.Setting:
    """`setting("Search3", stiffness="k_search", speed="10 mm/s")`."""
    return ir.Setting(target=target, values=tuple(ir.Assign(name=k, value=_expr(v)) for k, v in values.items()))


def primitive(name: str, description: str | None = None, *, force: bool | None = None, dof: int | None = None,
              motion: str | None = None, arm: bool | None = None, env: bool | None = None, one_way: bool | None = None,
              actors: int | None = None, min_actors: int | None = None, max_actors: int | None = None,
              lowers: str | None = None, **defaults) -> ir.PrimitiveDecl:
    """A declared primitive with the properties a file can declare (see docs/language.md)."""
    props: list[ir.Assign] = []
    for key, val in (("force", force), ("dof", dof), ("motion", motion), ("arm", arm), ("env", env), ("one_way", one_way),
                     ("actors", actors), ("min_actors", min_actors), ("max_actors", max_actors), ("lowers", lowers)):
        if val is None:
            continue
        if isinstance(val, bool):
            props.append(ir.Assign(name=key, value=ir.Bool(value=val)))
        elif isinstance(val, int):
            props.append(ir.Assign(name=key, value=ir.Number(value=float(val))))
        else:
            props.append(ir.Assign(name=key, value=ir.Ref(name=str(val))))
    props += [ir.Assign(name=k, value=_expr(v)) for k, v in defaults.items()]
    return ir.PrimitiveDecl(name=name, description=description, props=tuple(props))


def state(name: str, isolation: str | ir.Isolation | None = None, description: str | None = None, *,
          settings: Iterable[ir.Setting] = (), steps: Iterable[ir.Step] = (), guards: Iterable = (),
          senses: Iterable[ir.Sense] = (), use: int | None = None) -> ir.State:
    iso = expression(isolation) if isinstance(isolation, str) else isolation
    return ir.State(name=name, description=description, isolation=iso, use=use, settings=tuple(settings),
                    steps=tuple(steps), guards=tuple(guards), senses=tuple(senses))


def transition(source: str, target: str, description: str | None = None, *, when: str | None = None,
               bound: int | None = None, steps: Iterable[ir.Step] = ()) -> ir.Transition:
    cond = _cond(when) if when is not None else None
    return ir.Transition(source=source, target=target, description=description, when=cond, bound=bound, steps=tuple(steps))


def _cond(text: str) -> ir.Cond:
    from .loader import load_text

    doc = load_text(f"task condition\ntransition a -> b {{\n    when {text}\n}}\n", "<condition>", check=False)
    if not doc.parsed or not doc.task or not doc.task.transitions:
        raise CheckError(doc.diagnostics, doc.sources)
    return doc.task.transitions[0].when


def failure(name: str, description: str | None = None) -> ir.Failure:
    return ir.Failure(name=name, description=description)


def task(name: str, description: str | None = None, *, frame: str | None = None, plane: str | None = None,
         scene: str | None = None, initial: str | None = None, imports: Iterable[str] = (),
         fingers: Iterable[ir.Finger] = (), faces: Iterable[ir.Face] = (), params: Iterable[ir.Param] = (),
         primitives: Iterable[ir.PrimitiveDecl] = (), settings: Iterable[ir.Setting] = (),
         states: Iterable[ir.State] = (), transitions: Iterable[ir.Transition] = (),
         failures: Iterable[ir.Failure] = ()) -> ir.Task:
    return ir.Task(
        name=name, description=description, frame=frame, plane=plane, scene=scene, initial=initial,
        imports=tuple(ir.Import(path=p) for p in imports), fingers=tuple(fingers), faces=tuple(faces),
        params=tuple(params), primitives=tuple(primitives), settings=tuple(settings), states=tuple(states),
        transitions=tuple(transitions), failures=tuple(failures),
    )
