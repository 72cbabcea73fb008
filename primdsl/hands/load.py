"""Reading hand profiles from TOML, with every problem reported as ``file:line: message``.

Guarantees: `profile_from_text`, `load_profile` and `load_profiles` either return valid
`HandProfile`s or raise `ProfileError` whose messages name the file and the line of the
offending key or table (tomllib gives no value positions, so the lines come from a small
scan of the text: the line of the key, else of its ``[table]``/``[[finger]]`` header, else
line 1). All problems of a file are collected: syntax errors stop at the first (as tomllib
does), type errors are all reported, and the cross-field rules of `profile_problems` are
all reported once the types are right. Never a traceback for a bad file.
"""
from __future__ import annotations

import difflib
import re
import tomllib
from pathlib import Path

from pydantic import BaseModel, ValidationError

from primdsl.records import record
from primdsl.hands.profile import Arm, Finger, HandProfile, KeyPath, ProfileError, RuleViolations, format_path

_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\[\]]+?)\s*\]\]?\s*(#.*)?$")
_KEY = re.compile(
    r"""^\s*((?:[A-Za-z0-9_-]+|"[^"]*"|'[^']*')(?:\s*\.\s*(?:[A-Za-z0-9_-]+|"[^"]*"|'[^']*'))*)\s*="""
)
_TOML_POSITION = re.compile(r"\s*\(at line (\d+), column (\d+)\)$")


def default_profiles_dir() -> Path:
    """The shipped profiles: the installed package data ``primdsl.hand_profiles``, else the
    repository's ``hand_profiles/`` beside the ``primdsl`` package (a source checkout)."""
    try:
        from importlib.resources import files

        found = Path(str(files("primdsl.hand_profiles")))
        if found.is_dir() and any(found.glob("*.toml")):
            return found
    except (ModuleNotFoundError, TypeError):
        pass
    return Path(__file__).resolve().parents[2] / "hand_profiles"


def load_profile(path: str | Path) -> HandProfile:
    """Read and validate one profile file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as error:
        raise ProfileError([f"{path}:1: not UTF-8 text ({error.reason})"]) from None
    except OSError as error:
        raise ProfileError([f"{path}: cannot read: {error.strerror or error}"]) from None
    return profile_from_text(text, str(path))


def load_profiles(directory: str | Path | None = None) -> dict[str, HandProfile]:
    """Every ``*.toml`` profile of `directory` (default: `default_profiles_dir`), by hand name.

    Problems of all files are gathered into one `ProfileError`; two files giving the same
    hand name is a problem too.
    """
    directory = Path(directory) if directory is not None else default_profiles_dir()
    paths = sorted(directory.glob("*.toml"))
    if not paths:
        raise ProfileError([f"{directory}: no *.toml hand profiles"])
    profiles: dict[str, HandProfile] = {}
    files: dict[str, Path] = {}
    messages: list[str] = []
    for path in paths:
        try:
            profile = load_profile(path)
        except ProfileError as error:
            messages.extend(error.messages)
            continue
        if profile.name in profiles:
            line = key_lines(path.read_text(encoding="utf-8")).get(("name",), 1)
            messages.append(f"{path}:{line}: hand name {profile.name!r} is already used by {files[profile.name]}")
            continue
        profiles[profile.name] = profile
        files[profile.name] = path
    if messages:
        raise ProfileError(messages)
    return profiles


def profile_from_text(text: str, filename: str = "<profile>") -> HandProfile:
    """Parse and validate TOML `text`; `filename` is used in the messages."""
    deep = toml_nesting(text)
    if deep is not None:
        raise ProfileError([f"{filename}:{deep[0]}:{deep[1]}: nested more than {MAX_TOML_DEPTH} levels deep"])
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ProfileError([_syntax_message(error, text, filename)]) from None
    except RecursionError:  # pragma: no cover - toml_nesting refuses such a file first
        raise ProfileError([f"{filename}:1: nested too deeply to read"]) from None
    lines = key_lines(text)

    def report(problems: list[tuple[KeyPath, str]]) -> ProfileError:
        located = sorted(((line_of(lines, path), text) for path, text in problems), key=lambda item: item[0])
        return ProfileError([f"{filename}:{line}: {text}" for line, text in located])

    if "fingers" in data:
        raise report([(("fingers",), "unknown key 'fingers' (fingers are [[finger]] tables)")])
    try:
        return HandProfile.model_validate(data)
    except ValidationError as error:
        raise report(_type_problems(error)) from None
    except RuleViolations as error:
        raise report([(path, f"{format_path(path)}: {text}") for path, text in error.problems]) from None
    except RecursionError:  # a structure deep in dotted keys ([a.b.c...]): no brackets to count
        raise ProfileError([f"{filename}:1: nested too deeply to read"]) from None


def _syntax_message(error: tomllib.TOMLDecodeError, text: str, filename: str) -> str:
    message = str(error)
    found = _TOML_POSITION.search(message)
    if found:
        return f"{filename}:{found[1]}:{found[2]}: TOML syntax error: {message[: found.start()]}"
    message = message.replace(" (at end of document)", "")
    return f"{filename}:{max(text.count(chr(10)), 1)}: TOML syntax error: {message}"


def _type_problems(error: ValidationError) -> list[tuple[KeyPath, str]]:
    problems = []
    for item in error.errors(include_url=False):
        path: KeyPath = tuple(item["loc"])
        where = format_path(path)
        kind = item["type"]
        within = f"{format_path(path[:-1])}: " if len(path) > 1 else ""
        if kind == "missing":
            text = f"{within}missing key {path[-1]!r}"
        elif kind == "extra_forbidden":
            text = f"{within}unknown key {path[-1]!r}{_did_you_mean(path)}"
        elif kind == "literal_error":
            text = f"{where}: must be one of {item['ctx']['expected']}; got {_short(item['input'])}"
        else:
            text = f"{where}: {item['msg'][0].lower()}{item['msg'][1:]}; got {_short(item['input'])}"
        problems.append((path, text))
    return problems


def _short(value: object, limit: int = 60) -> str:
    """repr of a value a person can read in one line (a deep or long one cut short)."""
    try:
        text = repr(value)
    except RecursionError:
        text = f"a {type(value).__name__} nested too deeply to show"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _did_you_mean(path: KeyPath) -> str:
    model = _model_at(path[:-1])
    keys = [field.alias or name for name, field in model.model_fields.items()]
    close = difflib.get_close_matches(str(path[-1]), keys, n=1)
    return f" (did you mean {close[0]!r}?)" if close else f" (keys: {', '.join(keys)})"


def _model_at(path: KeyPath) -> type[BaseModel]:
    if path[:1] == ("finger",):
        return Finger
    if path[:1] == ("arm",):
        return Arm
    return HandProfile


def line_of(lines: dict[KeyPath, int], path: KeyPath) -> int:
    """The line of the longest prefix of `path` found in `lines`, else 1."""
    for end in range(len(path), 0, -1):
        if path[:end] in lines:
            return lines[path[:end]]
    return 1


@record(kw_only=False)
class KeyPlace:
    """Where a key and its value are written (1-based line; 1-based columns)."""

    line: int
    col: int  # of the key
    vcol: int  # of the value
    vend: int  # end of the value on its line (exclusive)


def key_places(text: str) -> dict[KeyPath, KeyPlace]:
    """Map key paths of a TOML text to where each is first written.

    Tables map to their header, ``[[finger]]`` tables to ("finger", index) (and the first
    also to ("finger",)). Lines inside multi-line strings and arrays are not mistaken for
    keys.
    """
    out: dict[KeyPath, KeyPlace] = {}
    table: KeyPath = ()
    counts: dict[KeyPath, int] = {}
    scanner = _ValueScanner()
    for number, line in enumerate(text.splitlines(), start=1):
        if scanner.inside:
            scanner.feed(line)
            continue
        header = _HEADER.match(line)
        if header:
            name = _split_key(header[2])
            where = KeyPlace(number, header.start(2) + 1, header.start(2) + 1, header.end(2) + 1)
            if header[1] == "[[":
                counts[name] = counts.get(name, -1) + 1
                table = name + (counts[name],)
                out.setdefault(name, where)
            else:
                table = name
            out.setdefault(table, where)
            continue
        key = _KEY.match(line)
        if key:
            rest = line[key.end():]
            v0 = key.end() + len(rest) - len(rest.lstrip())
            out.setdefault(table + _split_key(key[1]), KeyPlace(number, key.start(1) + 1, v0 + 1, _value_end(line, v0) + 1))
            scanner.feed(rest)
    return out


def key_lines(text: str) -> dict[KeyPath, int]:
    """Key path -> the line (1-based) where it is first written (`key_places`' lines)."""
    return {path: place.line for path, place in key_places(text).items()}


def _split_key(key: str) -> KeyPath:
    parts = re.findall(r"""[A-Za-z0-9_-]+|"[^"]*"|'[^']*'""", key)
    return tuple(part.strip("\"'") for part in parts)


class _ValueScanner:
    """Follows strings, comments and brackets of TOML values across lines."""

    def __init__(self, limit: int | None = None) -> None:
        self.depth = 0
        self.limit = limit
        self.over: int | None = None  # the column (1-based) where the depth first passed `limit`
        self.string: str | None = None  # the open multi-line string's quotes

    @property
    def inside(self) -> bool:
        return self.depth > 0 or self.string is not None

    def feed(self, line: str) -> None:
        i = 0
        while i < len(line):
            if self.string is not None:
                if self.string == '"""' and line[i] == "\\":
                    i += 2
                    continue
                if line.startswith(self.string, i):
                    self.string, i = None, i + 3
                    continue
                i += 1
                continue
            char = line[i]
            if line.startswith('"""', i) or line.startswith("'''", i):
                self.string, i = line[i : i + 3], i + 3
            elif char in "\"'":
                i = _skip_string(line, i)
            elif char == "#":
                return
            elif char in "[{":
                self.depth, i = self.depth + 1, i + 1
                if self.limit is not None and self.depth > self.limit and self.over is None:
                    self.over = i
            elif char in "]}":
                self.depth, i = max(self.depth - 1, 0), i + 1
            else:
                i += 1


def _skip_string(line: str, start: int) -> int:
    quote, i = line[start], start + 1
    while i < len(line) and line[i] != quote:
        i += 2 if quote == '"' and line[i] == "\\" else 1
    return i + 1


#: brackets ([ and {) a TOML file may nest; deeper is refused before parsing (tomllib
#: parses nesting by recursion, and no profile or story needs more than three levels)
MAX_TOML_DEPTH = 32


def toml_nesting(text: str) -> tuple[int, int] | None:
    """(line, column) of the first bracket that opens a level past `MAX_TOML_DEPTH`, or None.

    Strings and comments are skipped as TOML reads them; a table header counts its
    own brackets (one or two)."""
    scanner = _ValueScanner(limit=MAX_TOML_DEPTH)
    for number, line in enumerate(text.splitlines(), start=1):
        if not scanner.inside and "[" not in line and "{" not in line and "'" not in line and '"' not in line:
            continue
        scanner.feed(line)
        if scanner.over is not None:
            return number, scanner.over
    return None


def _value_end(line: str, start: int) -> int:
    """End of a one-line value (before a trailing comment)."""
    i, quote = start, None
    while i < len(line):
        c = line[i]
        if quote:
            if c == "\\" and quote == '"':
                i += 2
                continue
            if c == quote:
                quote = None
        elif c in "\"'":
            quote = c
        elif c == "#":
            break
        i += 1
    return len(line[:i].rstrip())
