"""`primdsl.passes.notation`: primitives, faces, actors and functional finger isolation."""
from __future__ import annotations

from primdsl.passes import notation

from passes_helpers import codes, scoped


def run(body: str):
    scope, sink = scoped(body)
    notation.run(scope, sink)
    return sink


def test_the_papers_state_c_is_clean() -> None:
    assert run("state c {\n    Grasp12(f1, env)/Search3(f2) or Press1(f1), Support2(env)/Search3(f2)\n}\n").items == []


def test_a_finger_in_two_groups_breaks_isolation() -> None:
    sink = run("state c {\n    Press1(f1)/Search3(f1)\n}\n")
    assert [d.code for d in sink.items] == ["I001"]


def test_unknown_primitive_actor_and_face_are_each_reported() -> None:
    sink = run("state c {\n    Prod1(f1)\n}\nstate d {\n    Press1(f7)\n}\nstate e {\n    Press9(f1)\n}\n")
    assert len(sink.items) == 3 and all(d.is_error for d in sink.items)
    assert [line for _, line in codes(sink)] == [8, 11, 14]


def test_the_environment_acts_only_where_its_primitive_lets_it() -> None:
    sink = run("state c {\n    Search3(env)\n}\n")
    assert len(sink.items) == 1 and sink.items[0].span.line == 8
