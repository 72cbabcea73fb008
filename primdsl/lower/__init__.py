"""Lowering: checked tasks -> hybrid position/force programs (state machines with guards)."""
from .assemble import lower_task
from .checks import FingerCaps, check_hand, check_program
from .program import Program, PState, from_json, json_schema, to_json
from .printer import listing, tables

__all__ = ["lower_task", "FingerCaps", "check_hand", "check_program", "Program", "PState", "from_json", "json_schema", "to_json", "listing", "tables"]
