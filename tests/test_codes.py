"""Diagnostic codes are stable and documented: every code the source emits is in
primdsl.codes.CODES and in docs/language.md, and every documented code is used."""
from __future__ import annotations

import re

from conftest import ROOT
from primdsl.codes import CODES

EMIT = re.compile(r"""(?:error|warning|_err|Diagnostic)\(\s*["']([A-Z]\d{3})["']|\.(?:error|warning)\(\s*["']([A-Z]\d{3})["']""")
# a code given to an exception that becomes a diagnostic: UnitError("...", "U006"); a code
# passed on to a helper that reports it: expect_sign(..., "V012"); a table of them: ("V012", False)
PASSED = re.compile(r"""(?:UnitError\(.*,\s*|expect_sign\(.*,\s*|:\s*\()["']([A-Z]\d{3})["']""")


def used_codes() -> set[str]:
    found: set[str] = set()
    for path in (ROOT / "primdsl").rglob("*.py"):
        text = path.read_text(encoding="utf-8")
        for m in EMIT.finditer(text):
            found.add(m.group(1) or m.group(2))
        found.update(m.group(1) for m in PASSED.finditer(text))
    return found


def test_every_emitted_code_is_registered():
    missing = used_codes() - set(CODES)
    assert not missing, f"codes emitted but not in primdsl/codes.py: {sorted(missing)}"


def test_every_registered_code_is_emitted():
    unused = set(CODES) - used_codes()
    assert not unused, f"codes in primdsl/codes.py that nothing emits: {sorted(unused)}"


def test_every_code_is_documented():
    doc = (ROOT / "docs" / "language.md").read_text(encoding="utf-8")
    for code, meaning in CODES.items():
        assert f"| {code} | {meaning} |" in doc, f"{code} missing from docs/language.md"
