"""Inputs an independent fuzzer found to crash or stall the front end, minimised: each
ends in a located diagnostic (or a one-line error), in bounded work."""
from __future__ import annotations

import os
import time

import pytest

from primdsl import api, loader, syntax

HEAD = "task t\nfinger f1\nface 1 normal (0, 0, 1)\n"
PRESS = "state a {\n    Press1(f1)\n}\n"


def codes(doc) -> list[tuple[str, int | None]]:
    return sorted((d.code, d.span.line if d.span else None) for d in doc.diagnostics)


# ------------------------------------------------------------------ comment lines


@pytest.mark.parametrize("comment", [
    "# " * 40,                 # took 36.8 s at 18 of them, tripling with each
    "#" * 60,                  # a banner
    "# banner " + " " * 60,    # trailing spaces
])
@pytest.mark.parametrize("newline", ["\n", "\r\n"])
def test_comment_lines_are_read_in_linear_time(comment, newline):
    text = (HEAD + comment + "\n" + comment + "\n" + PRESS).replace("\n", newline)
    t0 = time.process_time()
    doc = api.loads(text, "c.prim")
    assert time.process_time() - t0 < 1.0
    assert doc.ok, doc.render()


def test_a_line_beginning_with_or_still_continues_after_comments_and_blank_lines():
    text = HEAD + "state a {\n    Press1(f1)\n    # the other way\n\n    or Support1(env)\n}\n"
    doc = api.loads(text, "or.prim")
    assert doc.ok, doc.render()
    assert len(doc.task.states[0].isolation.alternatives) == 2


def test_loads_reads_line_endings_as_check_does(tmp_path):
    text = HEAD + "state a \"x\" {\r\n    Press1(f1)\r\n}\r\n\rtransition a -> b\rstate b {\r    Press1(f1)\r}\r\n"
    p = tmp_path / "crlf.prim"
    p.write_bytes(text.encode("utf-8"))
    from_file, from_text = api.load(p), api.loads(text, str(p))
    assert from_text.ok and from_file.ok
    assert from_text.task == from_file.task
    assert from_text.sources[str(p)].text == from_file.sources[str(p)].text


# ------------------------------------------------------------------ units and numbers


@pytest.mark.parametrize("unit", ["mm^-400", "mm^400", "s^99999999999999999999999", "(mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12)"])
def test_a_unit_out_of_range_is_u006(unit):
    doc = api.loads(f"task t\nparam p = 1 {unit}\n", "u.prim")
    assert ("U006", 2) in codes(doc), doc.render()


def test_a_unit_with_powers_in_range_is_fine():
    doc = api.loads(HEAD + "param a = 2 mm/s^2\nparam v = 1 m^3\n" + PRESS, "u.prim")
    assert doc.ok, doc.render()


NUMBERS = HEAD + """finger f2
param big = 1e309 N
param scaled = 1e306 kN
param ratio = 1 N / 0
param slow = -5 mm/s
state a {
    Press1(f1)
    set Press1 { force = -1 N; settle = -1 s }
    step s1 {
        move f2 by (0 mm, 0 mm, 1 mm) speed slow
        timeout -2 s
    }
    step s2 {
        move f2 by (0 mm, 0 mm, 1 mm) speed 0 mm/s
        until force(f1).z > 1 N for 0 s
        timeout 0 s
    }
}
"""


def test_numbers_that_are_not_finite_and_values_that_must_be_positive():
    doc = api.loads(NUMBERS, "n.prim")
    assert codes(doc) == [("V011", 5), ("V011", 6), ("V011", 7), ("V012", 13), ("V012", 17),
                          ("V013", 11), ("V013", 14), ("V013", 19), ("V014", 11)], doc.render()
    by = {(d.code, d.span.line): d.message for d in doc.diagnostics}
    assert by[("V012", 13)] == "a speed must be positive, not -5 mm/s"
    assert by[("V013", 11)] == "'settle' must be zero or more, not -1 s"
    assert all(d.span is not None for d in doc.diagnostics)


def test_a_lone_surrogate_is_f002_at_its_place_and_prints():
    doc = api.loads('task t "a\ud800b"\n', "s.prim")
    assert not doc.ok and codes(doc) == [("F002", 1)]
    assert doc.diagnostics[0].span.col == 10
    doc.render().encode("utf-8")  # the diagnostic itself must print


# ------------------------------------------------------------------ parameter chains


def _chain(n: int, cycle: bool = False) -> str:
    params = [f"param p{i} = p{(i + 1) % n if cycle else i + 1} + 1 N" for i in range(n)]
    last = [] if cycle else [f"param p{n} = 1 N"]
    return HEAD + "\n".join(params + last) + "\nstate a {\n    Press1(f1)\n    set Press1 { force = p0 }\n}\n"


def test_a_long_chain_of_parameters_defined_from_the_next_checks_and_compiles():
    doc = api.loads(_chain(2000), "chain.prim")
    assert doc.ok, doc.render()
    program, _ = api.lower_document(doc)
    assert program is not None and program.params["p0"] == pytest.approx(2001.0)


def test_a_long_cycle_of_parameters_is_one_m008():
    doc = api.loads(_chain(300, cycle=True), "cycle.prim")
    assert codes(doc) == [("M008", 4)]
    assert "through 'p1', 'p2', 'p3', 'p4' and 295 more" in doc.diagnostics[0].message


def test_parameters_on_a_cycle_and_off_it():
    doc = api.loads(HEAD + "param a = b + 1 N\nparam b = a\nparam c = c\nparam d = 2 N\n" + PRESS, "c.prim")
    assert codes(doc) == [("M008", 4), ("M008", 6)]
    assert doc.diagnostics[0].message == "parameter 'a' is defined in terms of itself through 'b'"


# ------------------------------------------------------------------ sizes and repeated work


def test_p012_expressions_do_not_parse_the_file_again(monkeypatch):
    deep = "(1 N + " * 130 + "1 N" + ")" * 130
    text = HEAD + "".join(f"param d{i} = {deep}\n" for i in range(40)) + PRESS
    calls = []
    real = syntax._lark_parse
    monkeypatch.setattr(syntax, "_lark_parse", lambda *a, **k: calls.append(1) or real(*a, **k))
    doc = api.loads(text, "deep.prim")
    assert [c for c, _ in codes(doc)] == ["P012"] * 40
    assert len(calls) == 1


def test_recovery_from_many_syntax_errors_in_a_large_file_is_bounded(monkeypatch):
    filler = "".join(f"param q{i}_{{k}} = {i} N  # words to make the file larger than it needs to be\n" for i in range(80))
    broken = HEAD + "".join(f"param bad{k} = = 1 N\n" + filler.format(k=k) for k in range(45)) + PRESS
    calls = []
    real = syntax._lark_parse
    monkeypatch.setattr(syntax, "_lark_parse", lambda *a, **k: calls.append(1) or real(*a, **k))
    doc = api.loads(broken, "big.prim")
    assert doc.errors and all(d.span for d in doc.errors)
    assert len(calls) <= 2 + syntax.RECOVERY_BUDGET // len(broken)
    syntax_errors = [d for d in doc.errors if d.code == "P001"]
    assert 1 <= len(syntax_errors) < 45
    assert "errors after this one are not reported" in syntax_errors[-1].notes[-1].message


def test_a_file_over_the_limit_is_f003_before_it_is_parsed(tmp_path, monkeypatch):
    monkeypatch.setattr(loader, "MAX_FILE_BYTES", 1000)
    p = tmp_path / "big.prim"
    p.write_text(HEAD + "#" * 1000 + "\n" + PRESS, encoding="utf-8")
    monkeypatch.setattr(syntax, "parse", None)  # never reached
    for doc in (api.load(p), api.loads(p.read_text(encoding="utf-8"), str(p))):
        assert codes(doc) == [("F003", None)]
        assert "larger than" in doc.diagnostics[0].message


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
def test_check_of_dev_zero_ends_at_once(cli):
    t0 = time.perf_counter()
    code, out, err = cli("check", "/dev/zero")
    assert code == 1 and "F003" in out + err
    assert time.perf_counter() - t0 < 5.0


def test_a_declared_primitives_defaults_are_checked_as_its_settings():
    text = HEAD + 'primitive Slide "slide" { lowers = translate; speed = -1 mm/s; distance = 1 s }\nstate a {\n    Slide1(f1)\n}\n'
    doc = api.loads(text, "decl.prim")
    assert [(d.code, d.span.line) for d in doc.errors] == [("V012", 4), ("U001", 4)], doc.render()
