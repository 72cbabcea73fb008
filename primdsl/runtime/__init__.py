"""Running programs: the interpreter, the scripted backend and its stories."""
from .interpreter import Interpreter, RunResult, Transition, run_program
from .backends import BACKENDS, make_backend
from .scripted import Reading, ScriptedBackend, SearchProfile, Story, default_story
from .story_file import StoryError, load_story

__all__ = [
    "Interpreter", "RunResult", "Transition", "run_program",
    "Reading", "ScriptedBackend", "SearchProfile", "Story", "StoryError", "default_story", "load_story",
    "BACKENDS", "make_backend",
]
