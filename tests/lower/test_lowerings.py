"""The table of lowerings: a lowering registered from outside primdsl (by a call or an
entry point) is checked and used like a built-in one; the table is one object."""
from __future__ import annotations

import importlib
import importlib.metadata
import sys
import textwrap

import pytest

import primdsl
from primdsl import api
from primdsl import units as U
from primdsl.lower import program as P
from primdsl.lowerings import LOWERINGS, Lowering, quantity, register_lowering
from primdsl.registry import RegistryError

TASK = '''task t
finger f1
face 1 "top" normal (0, 0, 1)

primitive Poke "push along a face's inward normal" {{
    force = true
    dof = 1
    motion = line
    arm = true
    env = false
    actors = 1
    lowers = {lowering}
}}

state A {{
    Poke1(f1)
    set Poke {{
        depth = {depth}
    }}
}}
'''


def _poke(ctx):
    """A position step of `depth` into the face (made up for the tests)."""
    for i, f in ctx.fingers:
        axis, sign = ctx.normal(i)
        ctx.claim(f, axis, P.AxisProgram(mode="p", target=ctx.scaled(ctx.param("depth"), sign), relative=True,
                                         speed=P.Const(value=0.01), source=ctx.text, span=ctx.span))
        ctx.hold_rest(f, {axis})
    ctx.done.append(P.Arrived(fingers=tuple(f for _, f in ctx.fingers)))


POKE = Lowering("poke_test", "a position step into the face", (quantity("depth", U.LENGTH, 0.001, "how far"),),
                {"done": "bool"}, _poke)


@pytest.fixture
def table(monkeypatch):
    """LOWERINGS as it is, put back after the test."""
    monkeypatch.setattr(LOWERINGS, "_entries", dict(LOWERINGS._entries))
    monkeypatch.setattr(LOWERINGS, "_origin", dict(LOWERINGS._origin))
    monkeypatch.setattr(LOWERINGS, "_pending", None)  # as in a fresh process: entry points not read yet
    return LOWERINGS


@pytest.fixture
def poke(table):
    return register_lowering(POKE)


def test_an_unregistered_lowering_is_an_error_of_the_check(table):
    doc = api.loads(TASK.format(lowering="poke_test", depth="2 mm"))
    assert "V003" in {d.code for d in doc.diagnostics}


def test_a_lowering_registered_from_outside_is_checked_and_used(poke):
    doc = api.loads(TASK.format(lowering="poke_test", depth="2 mm"))
    assert doc.ok, doc.render()
    program, diags = api.compile(doc)
    assert program is not None, api.render(diags)
    row = program.names["A"].fingers["f1"]
    assert row["z"].mode == "p" and row["z"].target == P.Const(value=-0.002) and row["z"].relative
    assert row["x"].mode == row["y"].mode == "p" and row["x"].target is None
    # its parameter has a unit, and the checks hold a task to it
    bad = api.loads(TASK.format(lowering="poke_test", depth="2 N"))
    assert "U001" in {d.code for d in bad.diagnostics if d.is_error}, bad.render()
    # and it runs: the finger goes 2 mm into the face
    be = primdsl.ScriptedBackend(program.fingers)
    assert primdsl.run_program(program, be).success
    assert be.position("f1")[2] == pytest.approx(-0.002)


def test_one_table_under_every_name():
    assert primdsl.LOWERINGS is LOWERINGS
    from primdsl import primitives

    assert primitives.LOWERINGS is LOWERINGS
    assert list(LOWERINGS)[:9] == ["hold", "press", "pull", "grasp", "search", "insert", "roll", "translate", "none"]
    for name in ("press", "grasp", "search", "insert"):
        low = LOWERINGS.get(name)
        assert callable(low.lower) and low.params, name
        assert all(p.dim is not None for p in low.params if p.kind == "quantity"), name
    assert LOWERINGS.get("none").lower is None
    assert LOWERINGS.origin("search") == "primdsl"


def test_register_refuses_a_taken_name_and_a_non_lowering(poke):
    with pytest.raises(RegistryError, match="registered already"):
        register_lowering(Lowering("press", "another press"))
    assert LOWERINGS.get("press").doc != "another press"
    with pytest.raises(TypeError):
        register_lowering("press")  # type: ignore[arg-type]
    register_lowering(POKE, replace=True)
    assert LOWERINGS.origin("poke_test") == __name__  # where it comes from: the module of its function


def _install(tmp_path, monkeypatch, module: str, source: str, entry: str, group: str = "primdsl.lowerings") -> None:
    """A distribution on sys.path declaring `entry` in `group`, as pip would leave it."""
    (tmp_path / f"{module}.py").write_text(textwrap.dedent(source), encoding="utf-8")
    info = tmp_path / f"{module}-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {module}\nVersion: 1.0\n", encoding="utf-8")
    (info / "entry_points.txt").write_text(f"[{group}]\n{entry}\n", encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.invalidate_caches()
    monkeypatch.delitem(sys.modules, module, raising=False)


PLUGIN = '''
from primdsl import units as U
from primdsl.lower import program as P
from primdsl.lowerings import Lowering, quantity


def poke(ctx):
    for i, f in ctx.fingers:
        axis, sign = ctx.normal(i)
        ctx.claim(f, axis, P.AxisProgram(mode="p", target=ctx.scaled(ctx.param("depth"), sign), relative=True,
                                         speed=P.Const(value=0.01), source=ctx.text, span=ctx.span))
        ctx.hold_rest(f, {axis})
    ctx.done.append(P.Arrived(fingers=tuple(f for _, f in ctx.fingers)))


LOWERING = Lowering("poke_ep", "a position step into the face", (quantity("depth", U.LENGTH, 0.001, "how far"),),
                    {"done": "bool"}, poke)
'''


def test_an_entry_point_extends_the_table_lazily_and_once(tmp_path, monkeypatch, table):
    _install(tmp_path, monkeypatch, "primdsl_poke_plugin", PLUGIN, "poke_ep = primdsl_poke_plugin:LOWERING")
    reads = []
    real = importlib.metadata.entry_points
    monkeypatch.setattr(importlib.metadata, "entry_points", lambda **kw: reads.append(kw) or real(**kw))
    LOWERINGS.get("press")  # a built-in name: no entry point is read
    assert not reads and "primdsl_poke_plugin" not in sys.modules
    doc = api.loads(TASK.format(lowering="poke_ep", depth="3 mm"))
    assert doc.ok, doc.render()
    program, diags = api.compile(doc)
    assert program is not None, api.render(diags)
    assert program.names["A"].fingers["f1"]["z"].target == P.Const(value=-0.003)
    assert "nothing" not in LOWERINGS and "nothing" not in LOWERINGS  # misses read no entry point again
    assert reads == [{"group": "primdsl.lowerings"}]
    assert LOWERINGS.origin("poke_ep") == "primdsl_poke_plugin (entry point)"


def test_a_broken_entry_point_is_a_diagnostic(tmp_path, monkeypatch, table):
    _install(tmp_path, monkeypatch, "primdsl_broken_plugin", "raise ImportError('no such thing')\n",
             "broken_ep = primdsl_broken_plugin:LOWERING")
    doc = api.loads(TASK.format(lowering="broken_ep", depth="3 mm"))
    v003 = [d for d in doc.diagnostics if d.code == "V003"]
    assert len(v003) == 1 and "cannot be loaded: ImportError: no such thing" in v003[0].message, doc.render()
