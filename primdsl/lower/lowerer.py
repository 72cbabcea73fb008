"""IR expressions and conditions -> runtime expressions in SI.

Parameters are folded to constants (a parameter is a value known before the run);
sensed values, primitive results and measurements stay symbolic. The check passes have
already verified names and units, so anything unexpected here is reported as M0xx and
lowered to a harmless constant rather than raised.
"""
from __future__ import annotations

import math

from .. import ir
from ..diagnostics import Sink
from ..passes.exprs import face_id
from ..passes.values import Folder
from ..passes.scope import Scope
from . import program as P
from primdsl.names import AXIS_INDEX


class Lowerer:
    """Expressions and conditions of one task, lowered with its folded parameters."""

    def __init__(self, scope: Scope, folder: Folder, sink: Sink) -> None:
        self.scope = scope
        self.folder = folder
        self.sink = sink

    def inward(self, face: str) -> tuple[float, float, float]:
        f = self.scope.faces.get(face)
        if f is None:
            return (0.0, 0.0, -1.0)
        n = [x.value if isinstance(x, ir.Number) else 0.0 for x in f.normal.items][:3]
        norm = math.sqrt(sum(v * v for v in n)) or 1.0
        return (-n[0] / norm, -n[1] / norm, -n[2] / norm)

    def expr(self, e: ir.Expr, scale: float = 1.0) -> P.PExpr:
        c = self.folder.fold(e, scale)
        if isinstance(c, float):
            return P.Const(value=c)
        k = e.kind
        if k == "ref":
            if e.name == "elapsed":
                return P.Measure(func="elapsed")
            if e.name in self.scope.sensed:
                return P.Sensed(name=e.name)
            self.sink.error("M009", f"'{e.name}' is not a single number here", e.span)
            return P.Const(value=0.0)
        if k == "neg":
            return P.Op(op="neg", args=(self.expr(e.operand, scale),))
        if k == "binop":
            return P.Op(op=e.op, args=(self.expr(e.left, scale), self.expr(e.right, scale)))
        if k == "attr":
            if isinstance(e.base, ir.Ref) and e.base.name not in self.scope.params and e.base.name not in self.scope.sensed:
                return P.Result(action=e.base.name, name=e.name)
            if isinstance(e.base, ir.Call):
                m = self.measure(e.base)
                return P.Measure(func=m.func, args=m.args, normal=m.normal, component=e.name)
        if k == "call":
            if e.func in ("abs", "min", "max"):
                return P.Op(op=e.func, args=tuple(self.expr(a, scale) for a in e.args))
            return self.measure(e)
        self.sink.error("M009", "this expression cannot be computed while running", e.span)
        return P.Const(value=0.0)

    def measure(self, e: ir.Call) -> P.Measure:
        args = tuple(a.name for a in e.args[:1] if isinstance(a, ir.Ref))
        if e.func == "force" and len(e.args) == 2:
            fid = face_id(e.args[1]) or ""
            return P.Measure(func="force_on", args=args, normal=self.inward(fid))
        if e.func in ("distance", "width") and len(e.args) == 2:
            args = tuple(a.name for a in e.args if isinstance(a, ir.Ref))
        if e.func == "contact" and len(e.args) == 2:
            return P.Measure(func="contact", args=args, threshold=self.expr(e.args[1]))
        return P.Measure(func=e.func, args=args)

    def cond(self, c: ir.Cond) -> P.PCond:
        k = c.kind
        if k == "and":
            return P.PAll(items=tuple(self.cond(x) for x in c.items))
        if k == "or":
            return P.PAny(items=tuple(self.cond(x) for x in c.items))
        if k == "not":
            return P.PNot(item=self.cond(c.item))
        hold = self.folder.fold(c.hold) if c.hold is not None else 0.0
        hold = hold if isinstance(hold, float) else 0.0
        if k == "compare":
            return P.PCompare(op=c.op, left=self.expr(c.left), right=self.expr(c.right), hold=hold)
        if isinstance(c.expr, ir.Bool):
            return P.PTrue() if c.expr.value else P.PNot(item=P.PTrue())
        return P.PTruth(expr=self.expr(c.expr), hold=hold)
