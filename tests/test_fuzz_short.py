"""A short fuzz of the front end, for CI (bench/fuzz.py runs the long one).

Generated and mutated task files go through check, fmt, report and compile in-process
(`fuzz.exercise`): no exception, every diagnostic with a location, formatted text that
reads back the same, each input under a second. Findings of the bugs already reported
are told apart (`fuzz.known_bug`); the tests at the end keep the bugs the fuzzer found
fixed.
"""
from __future__ import annotations

import importlib.util
import random
import sys
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("fuzz", ROOT / "bench" / "fuzz.py")
F = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("fuzz", F)
_spec.loader.exec_module(F)  # type: ignore[union-attr]
CORPUS = F.Corpus.load()
N_SEEDED = 100
SHORT = settings(max_examples=30, deadline=None, database=None,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def _new(findings: list) -> list:
    """Findings that are not one of the known bugs; timing is judged at 2 s in CI."""
    return [f for f in findings if F.known_bug(f) is None and not (f.kind == "slow" and f.seconds < 2.0)]


def _show(findings: list) -> str:
    return "\n\n".join(f"{f.kind} in {f.stage}: {f.message}\n{f.detail}\n--- input:\n{f.text}" for f in findings)


@SHORT
@given(st.randoms(use_true_random=False), st.sampled_from(sorted(F.GENERATORS)))
def test_generated_and_mutated_inputs(rng, gen):
    text = F.GENERATORS[gen](rng, CORPUS)
    found = _new(F.exercise(text, hands=rng.random() < 0.25).findings)
    assert not found, _show(found)


def test_seeded_inputs_reach_every_stage():
    """Reproducible inputs of bench/fuzz.py's mix: no new findings, and the mix
    reaches fmt, report and compile, not only the parser."""
    st_ = F.Stats()
    for i in range(N_SEEDED):
        gen, text = F.input_of(7, i, CORPUS)
        story, profile = F.extras_of(7, i, text)
        o = F.exercise(text, hands=i % 8 == 0, story=story, profile=profile)
        o.findings = _new(o.findings)
        st_.add(gen, text, o)
    assert not st_.findings, st_.findings[:3]
    assert st_.reached["check"] == N_SEEDED
    assert st_.reached.get("report", 0) >= N_SEEDED // 10 and st_.reached.get("compiled", 0) >= N_SEEDED // 10, st_.reached
    assert st_.reached.get("profile", 0) >= N_SEEDED // 10 and st_.reached.get("dryrun", 0) >= 1, st_.reached
    assert set(st_.by_generator) == set(F.GENERATORS)


def test_stress_inputs_of_the_second_fuzzer_go_through_cleanly():
    """Comment banners, parameter chains, huge numbers and exponents, values that must be
    positive, deep nesting, lone surrogates: every one a located diagnostic, in time."""
    for i in range(40):
        text = F.gen_stress(random.Random(f"stress:{i}"), CORPUS)
        found = _new(F.exercise(text).findings)
        assert not found, _show(found)


def test_the_stories_and_profiles_generated_are_read_as_the_cli_reads_them():
    from primdsl import api

    doc = api.load(ROOT / "tasks" / "childproof_cap.prim")
    good = [F.gen_story(random.Random(k), (ROOT / "tasks" / "childproof_cap.prim").read_text(encoding="utf-8")) for k in range(30)]
    o = F.exercise(doc.sources[doc.path].text, story=good[0], profile=F.gen_profile(random.Random(1)))
    assert "dryrun" in o.stages and "profile" in o.stages
    assert any(b"[[reading]]" in x for x in good) and any(b"[[search]]" in x for x in good)


def test_task_files_pass_every_stage_cleanly():
    for p in F.CORPUS_FILES[:-1]:  # the library is imported, not compiled on its own
        o = F.exercise(p.read_text(encoding="utf-8"), hands=True)
        assert not _new(o.findings), _show(o.findings)
        assert o.stages == ["check", "fmt", "report", "compiled"], (p.name, o.stages)


def test_a_crash_is_a_finding_with_a_small_reproducer(monkeypatch, tmp_path):
    """The harness itself: an exception in a stage is caught, minimised and written."""
    from primdsl import analysis

    def boom(doc, hands=()):
        if any(s.name == "strike" for s in doc.task.states):
            raise RuntimeError("injected")
        return real(doc, hands)

    real = analysis.report
    monkeypatch.setattr(analysis, "report", boom)
    text = (ROOT / "tasks" / "lighter.prim").read_text(encoding="utf-8")
    o = F.exercise(text)
    crash = [f for f in o.findings if f.kind == "crash"]
    assert crash and crash[0].stage == "report" and crash[0].exc_type == "RuntimeError"
    path = F.save_reproducer(crash[0], tmp_path, budget=40)
    small = path.read_text(encoding="utf-8")
    assert len(small) < len(text) and "state strike" in small
    assert "RuntimeError: injected" in path.with_suffix(".txt").read_text(encoding="utf-8")


def test_the_generator_is_reproducible():
    assert F.input_of(3, 17, CORPUS) == F.input_of(3, 17, CORPUS)
    assert F.gen_task(random.Random(5)) == F.gen_task(random.Random(5))


# ------------------------------------------------- bugs the fuzzer found, fixed
ORDER = '''task order "a transition written before its source state"
finger f1
face 1 normal (0, 0, 1)

transition b -> c

state a "press" {
    Press1(f1)
}

transition a -> b

state b "press again" {
    Press1(f1)
}

state c "press once more" {
    Press1(f1)
}
'''


def test_fmt_keeps_transitions_written_before_their_state(tmp_path):
    from primdsl import api

    doc = api.loads(ORDER, "order.prim")
    assert doc.ok
    path = tmp_path / "order.prim"
    path.write_text(ORDER, encoding="utf-8")
    res = api.format_file(path)
    assert res.refused is None, res.refused


def test_check_of_a_file_missing_one_brace_is_fast():
    from primdsl import api

    lines = (ROOT / "tasks" / "towel_picking.prim").read_text(encoding="utf-8").split("\n")
    k = next(i for i, x in enumerate(lines) if x == "    }" and i > 150)  # the end of step 'over' in state D
    text = "\n".join(lines[:k] + lines[k + 1:])
    t0 = time.perf_counter()
    doc = api.loads(text, "towel_missing_brace.prim")
    assert time.perf_counter() - t0 < 1.0
    assert doc.errors


def test_compile_on_an_infeasible_hand_points_at_the_task():
    from primdsl import api

    doc = api.load(ROOT / "tasks" / "childproof_cap.prim")
    program, diags = api.lower_document(doc, hand=str(ROOT / "hand_profiles" / "franka_hand.toml"))
    assert program is None and diags
    assert all(d.span is not None for d in diags), [(d.code, d.message[:60]) for d in diags]


PALM = """task palm "three fingers, one supports"
finger f1
finger f2
finger f3
face 1 normal (0, 0, 1)

state s1 "support" {
    Support1(f1)
}
"""


def test_compile_on_a_hand_that_maps_a_finger_to_the_palm():
    from primdsl import api

    doc = api.loads(PALM, "palm.prim")
    assert doc.ok
    api.lower_document(doc, hand=str(ROOT / "hand_profiles" / "utah_mit.toml"))



DUPLICATE = """task dup "a state declared twice"
finger f1
face 1 normal (0, 0, 1)

state a "one" {
    Press1(f1)
}

transition a -> b

state b "two" {
    Press1(f1)
}

state a "again" {
    Press1(f1)
}
"""


def test_fmt_of_a_state_declared_twice_prints_its_transitions_once(tmp_path):
    from primdsl import api

    doc = api.loads(DUPLICATE, "dup.prim")
    assert [d.code for d in doc.errors] == ["D001"]
    path = tmp_path / "dup.prim"
    path.write_text(DUPLICATE, encoding="utf-8")
    res = api.format_file(path)
    assert res.refused is None, res.refused
    assert path.read_text(encoding="utf-8").count("transition a -> b") == 1


def test_an_import_with_a_nul_byte_is_a_diagnostic():
    from primdsl import api

    doc = api.loads('import "\x00"\ntask t\n', "nul.prim")
    l001 = [d for d in doc.diagnostics if d.code == "L001"]
    assert l001 and l001[0].span is not None and "null" in l001[0].message


def test_fmt_keeps_a_component_of_a_number_apart_from_a_unit(tmp_path):
    """`0..x` (the x of the number 0.) printed as `0.x` read back as 0 with the unit x."""
    from primdsl import api

    text = ('task t\nfinger f2\nface 1 normal (0, 0, 1)\nparam r2 = 4 mm\n'
            'state A {\n    Support1(env)\n    step wait {\n        hold f2 until elapsed >= 0..x + r2\n    }\n}\n')
    path = tmp_path / "component.prim"
    path.write_text(text, encoding="utf-8")
    res = api.format_file(path)
    assert res.refused is None, res.refused
    assert "(0).x" in path.read_text(encoding="utf-8")


# ------------------------------------------------- the second fuzzer's, in stories and profiles
def test_a_broken_story_is_a_story_error(tmp_path):
    from primdsl import api
    from primdsl.runtime import StoryError

    doc = api.load(ROOT / "tasks" / "childproof_cap.prim")
    story = tmp_path / "short.toml"
    story.write_text('name = "short"\n[[reading]]\nstate = "test_free"\nfinger = "F0"\nforce = [1.0]\n', encoding="utf-8")
    with pytest.raises(StoryError):
        api.dry_run(doc, story)


def test_a_hand_profile_nested_deep_is_a_profile_error(tmp_path):
    from primdsl.hands import load_profile
    from primdsl.hands.profile import ProfileError

    text = (ROOT / "hand_profiles" / "fig6_minimal.toml").read_text(encoding="utf-8")
    path = tmp_path / "deep.toml"
    path.write_text(text.replace("[arm]", "coupled = " + "[" * 1000 + '"j"' + "]" * 1000 + "\n[arm]", 1), encoding="utf-8")
    with pytest.raises(ProfileError):
        load_profile(path)
