"""`none`: a primitive for analysis only; using one in a program is an error (M003)."""
from __future__ import annotations

from .base import Lowering, register_lowering

LOWERING = register_lowering(Lowering("none", "not executable: a primitive for analysis only"))
