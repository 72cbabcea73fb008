"""Scenes for the MuJoCo backend, and `SCENES`, the registry `primdsl run` finds them in.

Three kinds of scene in one `primdsl.registry.Registry`: the Python scenes (`towel_kit`,
`cap_kit`: the functions of `SceneKit`), the scene files shipped in ``scenes/data/``
(`spec` reads them, `data` builds them), and other packages' through the entry point group
``primdsl.scenes`` (a scene file's path, or a kit). `find` takes a name, an alias or a
file; each entry's `SceneOffer` lets `plan` refuse a task that does not fit before any
trial. Nothing here imports mujoco: `SceneEntry.kit()` does. docs/scenes.md has the rest.
"""
from __future__ import annotations

import importlib
from dataclasses import field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from primdsl.records import record
from primdsl.registry import Registry
from primdsl.sim.scenes.spec import SceneOffer

if TYPE_CHECKING:  # pragma: no cover
    from primdsl.lower.program import Program
    from primdsl.runtime.interpreter import RunResult
    from primdsl.sim.hands import HandSpec
    from primdsl.sim.scene import Scene, SimHand, Verdict
    from primdsl.sim.scenes.spec import SceneSpec

#: the shipped scene files
DATA_DIR = Path(__file__).resolve().parent / "data"
ENTRY_POINT_GROUP = "primdsl.scenes"


@record(kw_only=False)
class Mark:
    """What the harness saw when the program entered a state: sim time, the program
    state, the scene's ground truth (`SceneKit.truth`) and the program's sensed values."""

    t: float
    state: str
    truth: dict[str, Any] = field(default_factory=dict)
    values: dict[str, float] = field(default_factory=dict)


class SceneKit(Protocol):
    """The functions a scene offers the trial runner (module attributes of a kit)."""

    #: canonical scene name (what task files write)
    NAME: str
    #: seconds the hand keeps its last setpoints after the program ends, before the verdict
    VERDICT_SETTLE: float
    #: failure classes of `judge` that win over the program's own failure class
    OVERRIDES: frozenset[str]

    def make_scene(self, seed: int) -> "Scene":
        """The randomised scene of trial `seed` (same seed, same scene)."""
        ...

    def make_hand(self, spec: "HandSpec") -> "SimHand":
        """The simulated hand: the scene decides tip geometry and homes."""
        ...

    def truth(self, scene: "Scene", backend: Any) -> dict[str, Any]:
        """Ground truth now, for the harness only (never for the program); cheap."""
        ...

    def judge(self, scene: "Scene", backend: Any, program: "Program", result: "RunResult",
              marks: list[Mark]) -> "Verdict":
        """The physics verdict, and classes only ground truth can give (e.g. the program
        reported something the physics contradicts)."""
        ...


class SceneFileError(Exception):
    """A scene file with errors: `diagnostics` (located) and the `source` they point into."""

    def __init__(self, path: str, diagnostics: list, source: Any = None) -> None:
        self.path, self.diagnostics, self.source = path, diagnostics, source
        super().__init__(f"{path} has errors")

    def render(self) -> str:
        from primdsl.diagnostics import render_all

        return render_all(self.diagnostics, {self.path: self.source} if self.source is not None else {})


@record(kw_only=False)
class SceneEntry:
    """One scene of the registry. `module` is a Python kit's module, `path` a scene file,
    `entry_point` an entry point's ``module:attr`` (a kit's); `origin` says where it
    comes from."""

    name: str
    module: str | None = None
    aliases: tuple[str, ...] = ()
    description: str = ""
    path: str | None = None
    entry_point: str | None = None
    origin: str = "primdsl (Python)"
    offer: SceneOffer = SceneOffer()

    def kit(self) -> SceneKit:
        """The scene's kit (imports mujoco)."""
        if self.path is not None:
            got = _kits.get(self.path)
            if got is None:
                from primdsl.sim.scenes.data import DataKit

                got = _kits[self.path] = DataKit(load_spec(self.path))
            return got  # type: ignore[return-value]
        if self.module is not None:
            return importlib.import_module(self.module)  # type: ignore[return-value]
        from importlib.metadata import EntryPoint  # (an entry can travel to a worker process: no kit in it)

        return EntryPoint(self.name, self.entry_point or "", ENTRY_POINT_GROUP).load()


def _python_scenes(registry: "Registry[SceneEntry]") -> None:
    """primdsl's own scenes: the Python ones, then the shipped scene files."""
    for e in (
        SceneEntry("childproof_bottle", "primdsl.sim.scenes.cap_kit", ("childproof_cap", "cap", "bottle"),
                   "a child-proof medicine bottle: press and turn past the lugs, unscrew, lift the top off",
                   offer=SceneOffer({"1": (0.0, -1.0, 0.0), "2": (0.0, 1.0, 0.0), "3": (0.0, 0.0, 1.0)}, None, 2)),
        SceneEntry("towel_stack", "primdsl.sim.scenes.towel_kit", ("towel", "towels", "towel_picking"),
                   "a stack of folded towels on a table: open the top one at the back and lift it off",
                   offer=SceneOffer({"1": (0.0, 0.0, 1.0), "2": (0.0, 0.0, -1.0), "3": (-1.0, 0.0, 0.0)})),
    ):
        registry.register(e.name, e)
    for p in sorted(DATA_DIR.glob("*.toml")):
        try:
            e = file_entry(p, f"primdsl (data: {p.name})")
        except SceneFileError:  # pragma: no cover - tests/sim/scenes checks the shipped files
            continue
        registry.register(e.name, e, origin=f"primdsl (data: {p.name})")


def _plugin_entry(name: str, target: Any, value: str) -> SceneEntry:
    """The entry of what a ``primdsl.scenes`` entry point loads to: a scene file's path
    becomes a file entry; a kit gives its description and offer (``FACES``, ``FINGERS``,
    ``ALIASES`` attributes, optional)."""
    origin = f"entry point {value}"
    if isinstance(target, (str, Path)):
        f = file_entry(target, origin)
        return SceneEntry(name, None, f.aliases, f.description, f.path, None, f"{origin} ({target})", f.offer)
    faces = getattr(target, "FACES", None)
    fingers = getattr(target, "FINGERS", None)
    offer = SceneOffer({str(k): tuple(v) for k, v in faces.items()} if faces else None,
                       tuple(fingers) if isinstance(fingers, (list, tuple)) else None,
                       fingers if isinstance(fingers, int) else None)
    return SceneEntry(name, None, tuple(getattr(target, "ALIASES", ())),
                      (getattr(target, "__doc__", "") or "").strip().split("\n")[0], None, value, origin, offer)


#: every scene by name: primdsl's (registered on the first lookup) and other packages'
SCENES: "Registry[SceneEntry]" = Registry(ENTRY_POINT_GROUP, "scene", SceneEntry, adapt=_plugin_entry,
                                          builtin=_python_scenes)
_kits: dict[str, Any] = {}  # data kits by file path (a file is read once per process)
_loaded: dict[str, SceneEntry] = {}  # scene files loaded by path in this process, by name


def load_spec(path: str | Path) -> "SceneSpec":
    """A checked scene file; raises `SceneFileError` with every located error."""
    from primdsl.sim.scenes.spec import load_scene_file

    spec, diags = load_scene_file(path)
    if spec is None:
        from primdsl.source import Source

        try:
            src = Source(str(path), Path(path).read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError):
            src = None
        raise SceneFileError(str(path), diags, src)
    return spec


def file_entry(path: str | Path, origin: str | None = None) -> SceneEntry:
    """The entry of a scene file (raises `SceneFileError`)."""
    from primdsl.sim.scenes.spec import offer_of

    spec = load_spec(path)
    return SceneEntry(spec.name, None, spec.aliases, spec.description, str(Path(path).resolve()), None,
                      origin or f"file {path}", offer_of(spec))


def entries() -> list[tuple[str, SceneEntry | str]]:
    """Every scene of `SCENES` by name, other packages' loaded: its entry, or for a
    package's scene that cannot be loaded why not (one line)."""
    out: list[tuple[str, SceneEntry | str]] = []
    for n in SCENES.names():
        try:
            out.append((n, SCENES.find(n)))
        except Exception as exc:  # a package's scene file with errors, a kit that is not one
            out.append((n, f"scene {n!r} cannot be loaded: {type(exc).__name__}: {exc}"))
    return out


def names() -> list[str]:
    """Scene names, in registry order (other packages' scenes are not loaded)."""
    return SCENES.names()


def is_file(name: str) -> bool:
    """Whether a scene reference names a file (it ends in .toml or has a path in it)."""
    return name.strip().lower().endswith(".toml") or "/" in name or "\\" in name


def find(name: str, base: str | Path | None = None) -> SceneEntry | None:
    """The entry for a scene name or alias (case-blind), or for a scene file (relative to
    `base`, a directory); None when there is no such scene. A scene file with errors
    raises `SceneFileError`; a missing one is None."""
    if is_file(name):
        p = Path(name)
        if not p.is_absolute() and base is not None:
            p = Path(base) / p
        if not p.is_file():
            return None
        e = file_entry(p)
        _loaded[e.name] = e
        return e
    key = name.strip().lower()
    for n in SCENES.names():  # a name, then an alias of a scene loaded already
        if key == n.lower():
            return SCENES.get(n)
    for e in SCENES.registered():
        if key in e.aliases:
            return e
    if key in _loaded:
        return _loaded[key]
    return None


def kit(name: str) -> SceneKit:
    """The kit of a scene (imports it, and mujoco). KeyError for an unknown name."""
    e = _loaded.get(name) or find(name)
    if e is None:
        raise KeyError(f"unknown scene {name!r}; known: {', '.join(names())}")
    return e.kit()
