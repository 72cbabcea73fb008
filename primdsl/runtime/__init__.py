"""Running programs: the interpreter, its activities, the scripted backend and its stories,
and the backend registry. Names load on first use, so the check path (which looks up
activities for K009) does not import the interpreter."""
from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

_WHERE = {
    "Interpreter": "interpreter", "RunResult": "interpreter", "Transition": "interpreter", "run_program": "interpreter",
    "BACKENDS": "backends", "make_backend": "backends",
    "Reading": "scripted", "ScriptedBackend": "scripted", "SearchProfile": "scripted", "Story": "scripted",
    "default_story": "scripted",
    "StoryError": "story_file", "load_story": "story_file",
}
__all__ = sorted(_WHERE)

if TYPE_CHECKING:  # pragma: no cover
    from .backends import BACKENDS, make_backend
    from .interpreter import Interpreter, RunResult, Transition, run_program
    from .scripted import Reading, ScriptedBackend, SearchProfile, Story, default_story
    from .story_file import StoryError, load_story


def __getattr__(name: str) -> Any:
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'primdsl.runtime' has no attribute {name!r}")
    value = getattr(import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_WHERE))
