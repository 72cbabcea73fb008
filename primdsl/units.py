"""Units of the language: N, mm, N/mm, N/(mm/s), deg, s, g, Hz and their combinations.

A unit string parses to a `Unit`: a scale to SI and a dimension over (mass, length,
time, angle). Quantities are checked by dimension, so `N/mm` where a force is expected
is an error; values are converted to SI (m, N, s, rad, kg) when a program is lowered.
"""
from __future__ import annotations

import math
import re
from .records import record

# dimension exponents: (mass, length, time, angle)
Dim = tuple[int, int, int, int]
NONE: Dim = (0, 0, 0, 0)
LENGTH: Dim = (0, 1, 0, 0)
FORCE: Dim = (1, 1, -2, 0)
TIME: Dim = (0, 0, 1, 0)
ANGLE: Dim = (0, 0, 0, 1)
MASS: Dim = (1, 0, 0, 0)
VELOCITY: Dim = (0, 1, -1, 0)
STIFFNESS: Dim = (1, 0, -2, 0)  # N/m
DAMPING: Dim = (1, 0, -1, 0)  # N s/m
FREQUENCY: Dim = (0, 0, -1, 0)
ANGULAR_VELOCITY: Dim = (0, 0, -1, 1)

_ATOMS: dict[str, tuple[float, Dim]] = {
    "N": (1.0, FORCE),
    "mN": (1e-3, FORCE),
    "kN": (1e3, FORCE),
    "m": (1.0, LENGTH),
    "cm": (1e-2, LENGTH),
    "mm": (1e-3, LENGTH),
    "um": (1e-6, LENGTH),
    "s": (1.0, TIME),
    "ms": (1e-3, TIME),
    "min": (60.0, TIME),
    "rad": (1.0, ANGLE),
    "deg": (math.pi / 180.0, ANGLE),
    "rev": (2 * math.pi, ANGLE),
    "kg": (1.0, MASS),
    "g": (1e-3, MASS),
    "Hz": (1.0, FREQUENCY),
    "1": (1.0, NONE),
}

#: Names people use for dimensions, with the unit the language writes them in.
DIMENSION_NAMES: dict[Dim, tuple[str, str]] = {
    NONE: ("a plain number", ""),
    LENGTH: ("a length", "mm"),
    FORCE: ("a force", "N"),
    TIME: ("a duration", "s"),
    ANGLE: ("an angle", "deg"),
    MASS: ("a mass", "g"),
    VELOCITY: ("a speed", "mm/s"),
    STIFFNESS: ("a stiffness", "N/mm"),
    DAMPING: ("a damping", "N/(mm/s)"),
    FREQUENCY: ("a frequency", "Hz"),
    ANGULAR_VELOCITY: ("an angular speed", "deg/s"),
}


@record(kw_only=False)
class Unit:
    text: str
    scale: float  # multiply a value in this unit by scale to get SI
    dim: Dim


class UnitError(ValueError):
    """A unit that cannot be read; `code` is its diagnostic: U002 (unknown or malformed)
    or U006 (an exponent, or the scale to SI, out of range)."""

    def __init__(self, message: str, code: str = "U002") -> None:
        super().__init__(message)
        self.code = code


#: the largest power a unit is written with (mm^3, s^-2 ...); more is U006
MAX_EXPONENT = 12


_TOKEN = re.compile(r"\s*(?:([A-Za-z]+|1)(?:\^(-?\d+))?|([*/()]))")


def parse_unit(text: str) -> Unit:
    """Parse `N/(mm/s)`, `N*s/mm`, `mm/s^2`... Raises UnitError with a readable reason."""
    tokens: list[tuple[str, str | None]] = []
    pos = 0
    text_s = text.strip()
    while pos < len(text_s):
        m = _TOKEN.match(text_s, pos)
        if not m or m.end() == pos:
            raise UnitError(f"cannot read unit '{text}'")
        if m.group(3):
            tokens.append((m.group(3), None))
        else:
            tokens.append((m.group(1), m.group(2)))
        pos = m.end()
    it = iter(tokens + [("$", None)])
    cur = [next(it)]

    def advance() -> None:
        cur[0] = next(it)

    def atom() -> tuple[float, Dim]:
        tok, exp = cur[0]
        if tok == "(":
            advance()
            val = expr()
            if cur[0][0] != ")":
                raise UnitError(f"unbalanced parentheses in unit '{text}'")
            advance()
            return val
        if tok not in _ATOMS:
            raise UnitError(f"unknown unit '{tok}'" + _suggest(tok))
        scale, dim = _ATOMS[tok]
        advance()
        if exp and (len(exp.lstrip("-")) > 3 or abs(int(exp)) > MAX_EXPONENT):
            raise UnitError(f"the exponent in '{tok}^{exp}' is out of range: at most {MAX_EXPONENT} either way", "U006")
        n = int(exp) if exp else 1
        return scale**n, _mul(dim, n)

    def expr() -> tuple[float, Dim]:
        scale, dim = atom()
        while cur[0][0] in ("*", "/"):
            op = cur[0][0]
            advance()
            s2, d2 = atom()
            if op == "*":
                scale, dim = scale * s2, _add(dim, d2)
            else:
                scale, dim = scale / s2, _add(dim, _mul(d2, -1))
        return scale, dim

    scale, dim = expr()
    if cur[0][0] != "$":
        raise UnitError(f"cannot read unit '{text}'")
    if not 1e-200 < scale < 1e200:  # products of powers: far beyond any unit of the language
        raise UnitError(f"unit '{text}' is out of range: its scale to SI is {scale:g}", "U006")
    return Unit(text, scale, dim)


def _suggest(tok: str) -> str:
    import difflib

    close = difflib.get_close_matches(tok, list(_ATOMS), n=1)
    return f"; did you mean '{close[0]}'?" if close else ""


def _add(a: Dim, b: Dim) -> Dim:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3])


def _mul(a: Dim, n: int) -> Dim:
    return (a[0] * n, a[1] * n, a[2] * n, a[3] * n)


def dim_mul(a: Dim, b: Dim) -> Dim:
    return _add(a, b)


def dim_div(a: Dim, b: Dim) -> Dim:
    return _add(a, _mul(b, -1))


def describe(dim: Dim) -> str:
    """'a stiffness (N/mm)' for people."""
    if dim in DIMENSION_NAMES:
        name, unit = DIMENSION_NAMES[dim]
        return f"{name} ({unit})" if unit else name
    parts = []
    for sym, e in zip(("kg", "m", "s", "rad"), dim):
        if e:
            parts.append(sym if e == 1 else f"{sym}^{e}")
    return "a quantity in " + "*".join(parts)


def unit_of(dim: Dim) -> str:
    """The unit the language writes a dimension in (for display)."""
    return DIMENSION_NAMES.get(dim, ("", ""))[1]


_DISPLAY_SCALE = {unit: parse_unit(unit).scale for _, unit in DIMENSION_NAMES.values() if unit}


def from_si(value: float, dim: Dim) -> float:
    """An SI value in the language's display unit for its dimension."""
    unit = unit_of(dim)
    return value / _DISPLAY_SCALE[unit] if unit else value
