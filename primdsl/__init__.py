"""primdsl: a compiler and interpreter for primitive finger actions.

Tasks are written in the notation of Nagata & Yamanobe (`Press1(f1), Support2(env)/Search3(f2)`)
with the hybrid position/force specifications and state machines of Michelman & Allen.
Every name of the embedding API (`load`, `check`, `table_one`, `hand_mapping`, `compile`,
`run_program`, ...; docs/api.md) is importable from `primdsl` and loads on first use, so
`import primdsl` costs nothing and the check path never imports mujoco, numpy or matplotlib.
"""
from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

# name -> module that defines it
_WHERE: dict[str, str] = {
    # loading and checking
    "load": "api", "loads": "api", "check": "api", "document": "api", "check_states": "api", "render": "api",
    "Document": "loader", "CheckError": "diagnostics", "Diagnostic": "diagnostics", "Severity": "diagnostics",
    "Note": "diagnostics", "Source": "source", "Span": "source", "CODES": "codes",
    # building in Python and formatting
    "ir": "ir", "build": "build", "task": "build", "finger": "build", "face": "build", "param": "build",
    "quantity": "build", "primitive": "build", "state": "build", "transition": "build", "failure": "build",
    "expression": "build", "action": "build", "setting": "build",
    "format_task": "formatter", "format_file": "api", "FormatResult": "api",
    "schema": "api", "PrimitiveDef": "primitives", "BUILTINS": "primitives", "LOWERINGS": "primitives",
    # analysis
    "table_one": "analysis", "constraint_states": "analysis", "requirements": "analysis",
    "feasibility": "analysis", "feasibility_all": "analysis", "hand_mapping": "analysis", "HandMapping": "analysis",
    "report": "analysis", "Report": "analysis", "task_graph": "analysis", "choose_alternative": "analysis",
    "HandRequirements": "analysis", "FingerRequirement": "analysis", "Feasibility": "analysis", "Reason": "analysis",
    # hands
    "HandProfile": "hands", "load_profile": "hands", "load_profiles": "hands", "import_mjcf": "hands",
    "ProfileError": "hands",
    # lowering
    "compile": "api", "lower_document": "api", "Program": "lower", "PState": "lower", "AxisProgram": "lower.program", "FingerCaps": "lower",
    "program_tables": "api", "program_text": "api", "program_json": "api",
    # execution
    "Backend": "backend", "AxisCommand": "backend", "FingerInfo": "backend", "BackendFault": "backend",
    "HAND": "backend", "AXES": "backend",
    "Interpreter": "runtime", "RunResult": "runtime", "run_program": "runtime",
    "ScriptedBackend": "runtime", "Story": "runtime", "Reading": "runtime", "SearchProfile": "runtime",
    "default_story": "runtime", "load_story": "runtime", "dry_run": "api", "DryRun": "api",
    # simulation (imports mujoco on first use)
    "run_trials": "sim.sweep", "run_trial": "sim.run", "plan": "sim.run",
}

__all__ = sorted(_WHERE) + ["__version__"]

if TYPE_CHECKING:  # pragma: no cover - for type checkers and IDEs
    from . import build, ir
    from .analysis import (
        Feasibility, FingerRequirement, HandMapping, HandRequirements, Reason, Report, choose_alternative,
        constraint_states, feasibility, feasibility_all, hand_mapping, report, requirements, table_one, task_graph,
    )
    from .api import (
        DryRun, FormatResult, check, check_states, compile, document, dry_run, format_file, load, loads, lower_document, program_json,
        program_tables, program_text, render, schema,
    )
    from .backend import AXES, HAND, AxisCommand, Backend, BackendFault, FingerInfo
    from .build import action, expression, face, failure, finger, param, primitive, quantity, setting, state, task, transition
    from .codes import CODES
    from .diagnostics import CheckError, Diagnostic, Note, Severity
    from .formatter import format_task
    from .hands import HandProfile, ProfileError, import_mjcf, load_profile, load_profiles
    from .loader import Document
    from .lower import FingerCaps, Program, PState
    from .lower.program import AxisProgram
    from .primitives import BUILTINS, LOWERINGS, PrimitiveDef
    from .runtime import Interpreter, Reading, RunResult, ScriptedBackend, SearchProfile, Story, default_story, load_story, run_program
    from .sim.run import plan, run_trial
    from .sim.sweep import run_trials
    from .source import Source, Span


def __getattr__(name: str) -> Any:
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'primdsl' has no attribute {name!r}")
    mod = import_module(f"{__name__}.{module}")
    value = mod if name in ("ir", "build") and module == name else getattr(mod, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
