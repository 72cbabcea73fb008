"""What docstrings and docs name exists, modules say what they are for in a few lines, and
the repository names no machine of ours and no tracker.

Checked in every docstring of primdsl/, tests/ and bench/: each dotted name
`primdsl.x.y` resolves (a module, or an attribute of one) and each repository path
(`tests/...`, `docs/....md`, `primdsl/....py`, ...) exists (a glob matches something).
"""
from __future__ import annotations

import ast
import importlib
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOTTED = re.compile(r"`(primdsl(?:\.[A-Za-z_][A-Za-z0-9_]*)+)")
PATH = re.compile(r"(?<![\w./-])((?:primdsl|tests|docs|bench|tasks|hand_profiles|grammar|editors)/[\w./*-]*\w)")
#: entry point groups are named like modules but are not
ENTRY_POINT_GROUPS = {"primdsl.commands", "primdsl.scenes", "primdsl.backends", "primdsl.lowerings",
                      "primdsl.activities"}
#: a path after one of these is a file the command writes
OUTPUT_OPTIONS = ("--out ", "--json ", "-o ", "--save ", "--crashes ", "writes ", "written to `", "writes `", "writes into ")
#: a module docstring says what the module is for in a few lines; the details are in docs/
MODULE_DOCSTRING_LINES = 10
#: modules whose docstring is the reference of a format or protocol (kept whole on purpose)
LONG_ON_PURPOSE: set[str] = set()


def _sources() -> list[Path]:
    return sorted(p for d in ("primdsl", "tests", "bench") for p in (ROOT / d).rglob("*.py")
                  if p != Path(__file__).resolve())


def _docstrings(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            doc = ast.get_docstring(node, clean=False)
            if doc:
                out.append((getattr(node, "lineno", 1), doc))
    return out


def _resolves(dotted: str) -> bool:
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        try:
            for attr in parts[i:]:
                obj = getattr(obj, attr)
        except AttributeError:
            return False
        return True
    return False


def _exists(path: str) -> bool:
    path = path.rstrip(".")
    if any(ch in path for ch in "*?["):
        return any(ROOT.glob(path))
    return (ROOT / path).exists()


def test_named_modules_and_paths_exist() -> None:
    wrong = []
    for source in _sources():
        for line, doc in _docstrings(source):
            where = f"{source.relative_to(ROOT)}:{line}"
            for dotted in DOTTED.findall(doc):
                if dotted not in ENTRY_POINT_GROUPS and not _resolves(dotted):
                    wrong.append(f"{where}: {dotted}")
            for match in PATH.finditer(doc):
                written = doc[: match.start()].endswith(OUTPUT_OPTIONS)
                if not written and not _exists(match.group(1)):
                    wrong.append(f"{where}: {match.group(1)}")
    assert wrong == []


def test_paths_in_the_docs_exist() -> None:
    wrong = []
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = page.read_text(encoding="utf-8")
        for match in PATH.finditer(text):
            written = text[: match.start()].endswith(OUTPUT_OPTIONS)
            if not written and not _exists(match.group(1)):
                wrong.append(f"{page.relative_to(ROOT)}: {match.group(1)}")
    assert wrong == []


def _module_docstring_lines() -> dict[str, int]:
    out = {}
    for source in sorted((ROOT / "primdsl").rglob("*.py")):
        doc = ast.get_docstring(ast.parse(source.read_text(encoding="utf-8")))
        out[source.relative_to(ROOT).as_posix()] = doc.count("\n") + 1 if doc else 0
    return out


def test_module_docstrings_are_short() -> None:
    long = [f"{rel}: {n} lines" for rel, n in _module_docstring_lines().items()
            if n > MODULE_DOCSTRING_LINES and rel not in LONG_ON_PURPOSE]
    assert long == []


def test_the_exceptions_are_still_needed() -> None:
    lines = _module_docstring_lines()
    stale = sorted(rel for rel in LONG_ON_PURPOSE if lines.get(rel, 0) <= MODULE_DOCSTRING_LINES)
    assert stale == [], "short (or gone) now: take them out of LONG_ON_PURPOSE"


def _tracked() -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    return [ROOT / p for p in out.splitlines() if (ROOT / p).is_file()]


MACHINE = re.compile(r"/work/|/root/|/home/[a-z]|/Users/[A-Za-z]|\.venv/bin/(?!primdsl|python|pip)")
TRACKER = re.compile(r"\b(issue|issues|tracker|ticket)\b", re.IGNORECASE)


@pytest.mark.parametrize("pattern,what", [(MACHINE, "a path of a machine"), (TRACKER, "a word about the tracker")])
def test_the_repository_names_no_machine_and_no_tracker(pattern, what) -> None:
    found = []
    for path in _tracked():
        if path.suffix in (".png", ".stl", ".obj", ".msh") or path.name == "test_docstrings.py" \
                or "hand_profiles/models/" in path.as_posix():  # third-party models, shipped unchanged
            continue
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        for n, line in enumerate(text.splitlines(), 1):
            if pattern.search(line):
                found.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()[:100]}")
    assert found == [], what
