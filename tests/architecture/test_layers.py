"""The packages' imports point one way and no module imports itself back.

Every import statement of every module counts, function-level ones included; imports under
`if TYPE_CHECKING:` (never run) do not. The layers are those of docs/architecture.md.
"""
from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "primdsl"

#: lowest first; a module may import its own layer's modules and those of the layers below
LAYERS: tuple[frozenset[str], ...] = (
    frozenset({"names", "records", "registry", "source", "diagnostics", "codes", "units", "ir", "graphs", "patterns",
               "stdlib", "grammar", "hand_profiles"}),
    frozenset({"syntax", "formatter", "primitives", "lowerings", "hands"}),
    frozenset({"passes", "loader", "build"}),
    frozenset({"analysis"}), frozenset({"lower"}),  # apart: neither may import the other (checked below)
    frozenset({"backend", "runtime"}),
    frozenset({"api"}),
    frozenset({"sim"}),
    frozenset({"cli", "lsp", "__main__"}),
)
APART = ({"analysis"}, {"lower"})


def _module(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    return {_module(p): p for p in PACKAGE.rglob("*.py")}


def _imports(mods: dict[str, Path]) -> dict[str, set[str]]:
    """module -> the primdsl modules it imports (the package `primdsl` itself, a lazy
    facade, is left out)."""
    edges: dict[str, set[str]] = defaultdict(set)
    for name, path in mods.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        skip: set[int] = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
                skip.update(id(n) for n in ast.walk(node))
        here = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
        for node in ast.walk(tree):
            if id(node) in skip or not isinstance(node, (ast.Import, ast.ImportFrom)):
                continue
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                base = ".".join(here[: len(here) - node.level + 1]) if node.level else ""
                target = ".".join(x for x in (base, node.module or "") if x)
                subs = [f"{target}.{a.name}" for a in node.names if f"{target}.{a.name}" in mods]
                targets = subs if len(subs) == len(node.names) else [target, *subs]
            for t in targets:
                while t not in mods and "." in t:
                    t = t.rsplit(".", 1)[0]
                if t.startswith("primdsl") and t not in ("primdsl", name):
                    edges[name].add(t)
    return edges


def _cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module."""
    from primdsl.passes.order import components

    return [sorted(c) for c in components(sorted(edges), lambda m: sorted(edges.get(m, ()))) if len(c) > 1]


def _top(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "primdsl"


def _layer(top: str) -> int:
    for i, layer in enumerate(LAYERS):
        if top in layer:
            return i
    raise AssertionError(f"primdsl.{top} is in no layer of this test (add it to LAYERS and docs/architecture.md)")


def test_no_import_cycle() -> None:
    assert _cycles(_imports(_modules())) == []


def test_the_walker_finds_a_cycle() -> None:
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_layers_point_one_way() -> None:
    wrong = []
    for source, targets in _imports(_modules()).items():
        for target in targets:
            a, b = _top(source), _top(target)
            if a == b or a == "primdsl" or b == "primdsl":
                continue
            if _layer(b) > _layer(a) or ({a, b} == {"analysis", "lower"}):
                wrong.append(f"{source} imports {target}")
    assert wrong == []


def test_every_package_is_in_a_layer() -> None:
    for name in _modules():
        top = _top(name)
        if top != "primdsl":
            _layer(top)


#: names two or more modules share because they do one job at different layers (see
#: docs/architecture.md): a command and what it runs, a lowering and its activity, each
#: registry's interface, the backend protocol and its implementations
ONE_JOB_AT_LAYERS: dict[str, set[str]] = {
    "run.py": {"primdsl/cli/run.py", "primdsl/sim/run.py"},
    "sweep.py": {"primdsl/cli/sweep.py", "primdsl/sim/sweep.py"},
    "scene.py": {"primdsl/cli/scene.py", "primdsl/sim/scene.py"},
    "search.py": {"primdsl/lowerings/search.py", "primdsl/runtime/activities/search.py"},
    "insert.py": {"primdsl/lowerings/insert.py", "primdsl/runtime/activities/insert.py"},
    "base.py": {"primdsl/lowerings/base.py", "primdsl/runtime/activities/base.py"},
    "backend.py": {"primdsl/backend.py", "primdsl/sim/backend.py", "primdsl/sim/articulated/backend.py"},
}


def test_no_two_modules_of_one_name_do_different_jobs() -> None:
    by_name: dict[str, set[str]] = defaultdict(set)
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(ROOT).as_posix()
        if path.name != "__init__.py":
            by_name[path.name].add(rel)
    shared = {name: paths for name, paths in by_name.items() if len(paths) > 1}
    assert shared == {name: paths for name, paths in ONE_JOB_AT_LAYERS.items() if name in shared}
    assert set(shared) == set(ONE_JOB_AT_LAYERS)  # a name that is no longer shared leaves the table
