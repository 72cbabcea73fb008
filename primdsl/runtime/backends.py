"""The backends a program can run on by name: `BACKENDS`, a registry of factories
``factory(program, **options) -> Backend``. primdsl registers ``scripted`` (no physics,
forces from a story); a package that drives a real hand registers its own through the
entry point group ``primdsl.backends``, and `primdsl exec TASK --backend NAME` runs a
task on it. (The MuJoCo trial runner builds its own backends with their scenes.)"""
from __future__ import annotations

from typing import Any, Callable

from ..backend import Backend
from ..registry import Registry

BackendFactory = Callable[..., Backend]

BACKENDS: Registry[BackendFactory] = Registry("primdsl.backends", "backend")


def _scripted(program: Any, story: str | None = None, control_period: float = 0.001) -> Backend:
    """The scripted backend of `primdsl dryrun`: the program's default story (the first way
    forward of every state), or the story TOML file `story`."""
    from .scripted import ScriptedBackend, default_story
    from .story_file import load_story

    base = default_story(program)
    chosen = load_story(story, base, program) if story else base
    return ScriptedBackend(program.fingers, chosen, control_period=float(control_period), ramps=True)


BACKENDS.register("scripted", _scripted)


def make_backend(name: str, program: Any, **options: Any) -> Backend:
    """A backend of the registry for `program`; `RegistryError` for an unknown name."""
    return BACKENDS.get(name)(program, **options)
