"""Properties of the analysis over small tasks built from valid pieces.

- the analysis of any task that checks clean never raises, in any report format;
- report and compile agree: a task is feasible on a hand exactly when `compile --hand` has
  no error;
- requirements never shrink when a state is added: independent fingers, sensor fingers and
  independent pairs only grow, the chosen fixed set leaves no fewer moving fingers and no
  fewer DOF, the requirements under any fixed set valid for both only grow, and a hand that
  can do the bigger task can do the smaller one.
"""
from __future__ import annotations

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from primdsl import api
from primdsl.analysis import derive, feasibility_all, fixed_sets, report, table_one
from primdsl.analysis.derivation import LEVELS, violation
from primdsl.analysis.state_graph import task_graph
from primdsl.graphs import to_dot, to_mermaid
from primdsl.graphs import to_svg
from primdsl.hands import load_profiles

FINGERS = ("f1", "f2", "f3")
HEAD = """task gen "generated"
plane xz
finger f1
finger f2
finger f3
face 1 normal (0, 0, 1)
face 2 normal (0, 0, -1)
face 3 normal (-1, 0, 0)
set Insert {
    direction = +x
}
"""
SINGLE = ("Press1({})", "Support3({})", "Search3({})", "Insert2({})", "Grasp12({}, env)", "Press3({})")
PAIR = ("Grasp12({}, {})", "Press3({}, {})", "Support3({}, {})")
ENV = ("Support2(env)", "Grasp2(env)")
PROFILES = list(load_profiles().values())
SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.filter_too_much,
                                                                          HealthCheck.too_slow])


@st.composite
def group(draw, fingers: list[str]) -> str:
    """Primitive actions joined by ',' in which every finger of `fingers` takes part."""
    actions: list[str] = []
    todo = list(fingers)
    while todo:
        f = todo.pop(0)
        if todo and draw(st.booleans()):
            g = todo.pop(0)
            actions.append(draw(st.sampled_from(PAIR)).format(f, g))
        else:
            actions.append(draw(st.sampled_from(SINGLE)).format(f))
    if len(fingers) >= 2 and draw(st.booleans()):
        actions.append(draw(st.sampled_from(PAIR)).format(fingers[0], fingers[-1]))
    return ", ".join(actions)


@st.composite
def alternative(draw) -> str:
    fingers = draw(st.lists(st.sampled_from(FINGERS), unique=True, max_size=3))
    n = draw(st.integers(1, max(1, len(fingers))))
    where = [draw(st.integers(0, n - 1)) for _ in fingers]
    groups = [[f for f, k in zip(fingers, where) if k == i] for i in range(n)]
    parts = [draw(group(g)) for g in groups if g]
    env = draw(st.sampled_from((None, *ENV)))
    if env and parts and draw(st.booleans()):
        parts[0] += ", " + env
    elif env or not parts:
        parts.append(env or "Support2(env)")
    return "/".join(parts)


@st.composite
def state_form(draw) -> str:
    alts = draw(st.lists(alternative(), min_size=1, max_size=2))
    text = " or ".join(alts)
    if len(alts) > 1 and draw(st.booleans()):
        text += f"\n    use {draw(st.integers(1, len(alts)))}"
    return text


def task(forms: list[str]) -> str:
    names = [f"S{i}" for i in range(len(forms))]
    body = []
    for i, (name, form) in enumerate(zip(names, forms)):
        body.append(f"state {name} {{\n    {form}\n}}\n")
        if i + 1 < len(names):
            body.append(f"transition {name} -> {names[i + 1]}\n")
    return HEAD + "".join(body)


def clean(forms: list[str]):
    doc = api.loads(task(forms))
    assume(doc.ok)
    return doc


@SETTINGS
@given(st.lists(state_form(), min_size=1, max_size=4))
def test_analysis_of_a_clean_task_never_raises(forms: list[str]) -> None:
    doc = clean(forms)
    rep = report(doc, PROFILES)
    for fmt in ("text", "md", "json", "html"):
        assert rep.render(fmt)
    assert all(len(line) <= 88 for line in rep.to_text().splitlines())
    graph = task_graph(doc)
    assert to_dot(graph) and to_mermaid(graph) and to_svg(graph)
    req = rep.requirements
    for name, need in req.fingers.items():
        assert need.reasons, name
        assert (need.dof == 0) is need.fixed
    assert violation(rep.table, frozenset(f for f, n in req.fingers.items() if n.fixed)) is None


def _moving_and_dof(req) -> tuple[int, int]:
    moving = [n for n in req.fingers.values() if not n.fixed]
    return len(moving), sum(n.dof for n in moving)


@SETTINGS
@given(st.lists(state_form(), min_size=1, max_size=3), state_form())
def test_requirements_never_shrink_when_a_state_is_added(forms: list[str], extra: str) -> None:
    small, big = clean(forms), clean([*forms, extra])
    ts, tb = table_one(small), table_one(big)
    rs, rb = report(small).requirements, report(big).requirements
    assert rb.independent_fingers >= rs.independent_fingers
    assert set(rs.independent_pairs) <= set(rb.independent_pairs)
    assert {f for f, n in rs.fingers.items() if n.force_sensor} <= {f for f, n in rb.fingers.items() if n.force_sensor}
    assert _moving_and_dof(rb) >= _moving_and_dof(rs)
    for fixed in fixed_sets(tb):
        assert violation(ts, fixed) is None  # valid for the bigger task: valid for the smaller
        for a, b in ((derive(ts, fixed), derive(tb, fixed)),  # from Table I alone, and from the programs
                     (derive(ts, fixed, program=small.program), derive(tb, fixed, program=big.program))):
            for f in FINGERS:
                na, nb = a.fingers[f], b.fingers[f]
                assert na.dof <= nb.dof and LEVELS.index(na.motion) <= LEVELS.index(nb.motion)
                assert na.force_sensor <= nb.force_sensor
                assert set(na.driven or ()) <= set(nb.driven or ())
    for s, b in zip(feasibility_all(small, PROFILES), feasibility_all(big, PROFILES)):
        assert s.feasible or not b.feasible, (s.hand, s.unmet, b.mapping)


@SETTINGS
@given(st.lists(state_form(), min_size=1, max_size=3))
def test_feasible_exactly_when_compile_on_the_hand_has_no_error(forms: list[str]) -> None:
    doc = clean(forms)
    for answer, profile in zip(feasibility_all(doc, PROFILES), PROFILES):
        _, diags = api.compile(doc, hand=profile)
        errors = [d.code for d in diags if d.is_error]
        assert answer.feasible == (not errors), (profile.name, answer.unmet, errors)
