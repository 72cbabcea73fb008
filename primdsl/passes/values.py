"""Values known before the run: parameters folded to constants in SI.

`Folder` computes every parameter's value once, what it depends on first (an iterative
order, so a chain of definitions of any length folds without recursion), and folds any
expression of numbers, parameters and arithmetic; what depends on the run (sensed values,
measurements) is None. The check passes use it to hold speeds, durations and forces to
their signs (V011-V014) and the lowering to turn parameters into constants.
"""
from __future__ import annotations

import math

from .. import ir
from .. import units as U
from ..diagnostics import Sink
from .order import components, expr_refs, is_cycle
from .scope import Scope


def unit_scale(unit: str | None) -> float:
    if unit is None:
        return 1.0
    try:
        return U.parse_unit(unit).scale
    except U.UnitError:
        return 1.0


class Folder:
    """Parameter values in SI, computed once per task."""

    def __init__(self, scope: Scope, sink: Sink) -> None:
        self.scope = scope
        self.sink = sink
        self.values: dict[str, float | tuple[float, ...]] = {}
        self._busy: set[str] = set()
        params = scope.params

        def deps(n: str) -> list[str]:
            return [r for r in expr_refs(params[n].value) if r in params]

        self._cyclic: set[str] = set()
        for comp in components(params, deps):  # what a parameter depends on first: no deep recursion
            if is_cycle(comp, deps):  # (the check passes report it, M008, with the loop)
                self._cyclic.update(comp)
                self.sink.error("M008", f"parameter '{comp[0]}' is defined in terms of itself", params[comp[0]].span)
            else:
                self.param(comp[0])

    def param(self, name: str) -> float | tuple[float, ...] | None:
        if name in self.values:
            return self.values[name]
        if name in self._cyclic:
            return None
        if name in self._busy:
            self.sink.error("M008", f"parameter '{name}' is defined in terms of itself", self.scope.params[name].span)
            return None
        self._busy.add(name)
        v = self.fold(self.scope.params[name].value)
        self._busy.discard(name)
        if v is not None:
            self.values[name] = v
        return v

    def fold(self, e: ir.Expr, scale: float = 1.0) -> float | tuple[float, ...] | None:
        """A constant expression in SI, or None if it depends on the run."""
        k = e.kind
        if k == "number":
            return e.value * (unit_scale(e.unit) if e.unit else scale)
        if k == "vector":
            s = unit_scale(e.unit) if e.unit else scale
            items = [self.fold(x, s) for x in e.items]
            if any(not isinstance(x, float) for x in items):
                return None
            return tuple(items)  # type: ignore[arg-type]
        if k == "ref":
            if e.name in self.scope.params:
                return self.param(e.name)
            return None
        if k == "neg":
            v = self.fold(e.operand, scale)
            if isinstance(v, float):
                return -v
            if isinstance(v, tuple):
                return tuple(-x for x in v)
            return None
        if k == "binop":
            a, b = self.fold(e.left, scale), self.fold(e.right, scale)
            if a is None or b is None:
                return None
            return _arith(e.op, a, b)
        if k == "bool":
            return 1.0 if e.value else 0.0
        return None


def _arith(op: str, a, b):
    def one(x: float, y: float) -> float:
        if op == "+":
            return x + y
        if op == "-":
            return x - y
        if op == "*":
            return x * y
        return x / y if y != 0 else math.copysign(math.inf, x) if x else math.nan

    if isinstance(a, tuple) and isinstance(b, tuple):
        return tuple(one(x, y) for x, y in zip(a, b))
    if isinstance(a, tuple):
        return tuple(one(x, b) for x in a)
    if isinstance(b, tuple):
        return tuple(one(a, y) for y in b)
    return one(a, b)
