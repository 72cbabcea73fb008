"""Inputs of the front-end fuzzer (bench/fuzz.py): the corpus and the generators.

Every generator takes a `random.Random` (so hypothesis can drive it with ``st.randoms()``
and a failure shrinks) and the `Corpus` (``tasks/*.prim`` and the shipped library, their
tokens by class, the grammar's keywords) and returns a task file's text:

* `gen_task`: a task file from scratch, seven in ten dimensionally consistent;
* `gen_token`: token-level mutations of a corpus file;
* `gen_line`: line and block mutations;
* `gen_char`: character-level noise.

`input_of(seed, i, corpus)` is input i of seed `seed`: reproducible.
"""
from __future__ import annotations

import random
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

ROOT = Path(__file__).resolve().parents[1]
CORPUS_FILES = sorted((ROOT / "tasks").glob("*.prim")) + [ROOT / "primdsl" / "stdlib" / "michelman.prim"]


# ---------------------------------------------------------------------- the corpus
_TOKEN = re.compile(r'''(?P<STRING>"([^"\\\n]|\\.)*")|(?P<COMMENT>\#[^\n]*)|(?P<NL>\n)|(?P<WS>[ \t]+)
    |(?P<NUMBER>([0-9]+\.[0-9]*|\.[0-9]+|[0-9]+)([eE][+-]?[0-9]+)?)|(?P<DIRECTION>[+-][xyz](?![A-Za-z0-9_]))
    |(?P<NAME>[A-Za-z_][A-Za-z0-9_]*)|(?P<OP>->|>=|<=|==|!=|[-+*/=<>:;,.(){}\[\]^_\\])|(?P<OTHER>.)''', re.X)


def tokens(text: str) -> list[tuple[str, str]]:
    """(class, text) of every token, whitespace and newlines included: joined, the input."""
    return [(m.lastgroup or "OTHER", m.group(0)) for m in _TOKEN.finditer(text)]


def _grammar_keywords() -> list[str]:
    g = (ROOT / "grammar" / "primdsl.lark").read_text(encoding="utf-8")
    return sorted({m.group(1) for m in re.finditer(r'"([^"\\]+)"', g)})


@dataclass
class Corpus:
    texts: list[str]
    pools: dict[str, list[str]]
    keywords: list[str]

    @classmethod
    def load(cls) -> "Corpus":
        texts = [p.read_text(encoding="utf-8") for p in CORPUS_FILES]
        pools: dict[str, set[str]] = {}
        for t in texts:
            for k, v in tokens(t):
                if k not in ("WS", "NL"):
                    pools.setdefault(k, set()).add(v)
        return cls(texts, {k: sorted(v) for k, v in pools.items()}, _grammar_keywords())


EDGE_NUMBERS = ["0", "0.0", "-0", "1e-9", "1e9", "1e308", "1e400", "99999999999999999999", ".5", "00012",
                "3.", "1e-400", "-1", "7", "1000000", "0.0001"]
UNITS = ["mm", "N", "s", "mm/s", "deg", "N/mm", "N/(mm/s)", "Hz", "g", "rad", "kg", "ms", "mN", "m", "rev",
         "N*s", "kg/s^2", "mm^2", "(N)", "min", "um"]
WEIRD = ["\x00", "\t", "\r", "\r\n", "\\\n", "\u00a0", "\u2028", "é", "→", "\ufeff", "\x1b", "{", "}", "(", ")",
         '"', "#", ";", "\\", "or", "/", ",", "->", "_"]


# ---------------------------------------------------------------------- generators
def gen_token(rng: random.Random, c: Corpus) -> str:
    """Token-level mutations of a corpus file (1-4 operations)."""
    toks = tokens(rng.choice(c.texts))
    for _ in range(rng.randint(1, 4)):
        idx = [i for i, (k, _) in enumerate(toks) if k not in ("WS", "NL")]
        if not idx:
            break
        i = rng.choice(idx)
        k, v = toks[i]
        op = rng.randrange(7)
        if op == 0 and c.pools.get(k):
            toks[i] = (k, rng.choice(c.pools[k]))
        elif op == 1:
            toks[i] = ("NUMBER", rng.choice(EDGE_NUMBERS)) if k == "NUMBER" else (k, rng.choice(c.pools["NAME"]))
        elif op == 2:
            del toks[i]
        elif op == 3:
            toks.insert(i, toks[i])
        elif op == 4 and i + 2 < len(toks):
            toks[i], toks[i + 2] = toks[i + 2], toks[i]
        elif op == 5:
            toks.insert(i, ("NAME", " " + rng.choice(c.keywords) + " "))
        else:
            toks.insert(i, ("NAME", " " + rng.choice(UNITS)))
    return "".join(v for _, v in toks)


def _blocks(lines: list[str]) -> list[tuple[int, int]]:
    """(first, last) line of every top-level ``{ ... }`` block."""
    out, start, depth = [], None, 0
    for n, line in enumerate(lines):
        opens, closes = line.count("{"), line.count("}")
        if depth == 0 and opens > closes:
            start = n
        depth = max(0, depth + opens - closes)
        if depth == 0 and start is not None and closes:
            out.append((start, n))
            start = None
    return out


def gen_line(rng: random.Random, c: Corpus) -> str:
    """Line and block mutations of a corpus file (1-3 operations)."""
    lines = rng.choice(c.texts).split("\n")
    for _ in range(rng.randint(1, 3)):
        n = len(lines)
        if n == 0:
            break
        i, j = rng.randrange(n), rng.randrange(n)
        op = rng.randrange(7)
        if op == 0:
            del lines[i]
        elif op == 1:
            lines.insert(i, lines[i])
        elif op == 2:
            lines[i], lines[j] = lines[j], lines[i]
        elif op == 3:
            lines.insert(j, lines.pop(i))
        elif op == 4:
            other = rng.choice(c.texts).split("\n")
            lines.insert(i, rng.choice(other))
        else:
            blocks = _blocks(lines)
            if blocks:
                a, b = rng.choice(blocks)
                if op == 5:
                    del lines[a:b + 1]
                else:
                    lines[b + 1:b + 1] = lines[a:b + 1]
    return "\n".join(lines)


def gen_char(rng: random.Random, c: Corpus) -> str:
    """Character-level noise on a corpus file."""
    s = rng.choice(c.texts)
    for _ in range(rng.randint(1, 6)):
        i = rng.randrange(len(s) + 1)
        op = rng.randrange(3)
        if op == 0:
            s = s[:i] + s[i + rng.randint(1, 30):]
        elif op == 1:
            s = s[:i] + rng.choice(WEIRD) + s[i:]
        else:
            s = s[:i] + chr(rng.randrange(0x20, 0x2FF)) + s[i:]
    return s


NORMALS = ["(0, 0, 1)", "(0, 0, -1)", "(1, 0, 0)", "(-1, 0, 0)", "(0, 1, 0)", "(0, -1, 0)", "(0, 0, 0)", "(1, 1, 0)"]
PRIMS = {"Support": [], "Press": ["force"], "Grasp": ["force", "touch_force", "close_force", "speed", "fixed"],
         "Search": ["stiffness", "force", "speed", "stroke", "direction"],
         "Insert": ["depth", "speed", "direction", "push_limit"],
         "Roll": ["angle", "radius", "speed", "delay"], "Pull": ["force"], "Lift": ["distance", "speed"]}
VALUES = {"force": ["1 N", "0.5 N", "-2 N", "f_a"], "touch_force": ["0.3 N"], "close_force": ["1 N"],
          "speed": ["10 mm/s", "50 mm/s", "0 mm/s", "v_a"], "stiffness": ["(20, 200, 200) N/m", "20 N/mm"],
          "stroke": ["30 mm"], "direction": ["+x", "-z", "+y"], "depth": ["10 mm"], "push_limit": ["2 N"],
          "angle": ["90 deg", "1 rad"], "radius": ["15 mm", "r_a"], "delay": ["0.2 s"], "distance": ["1 mm", "30 mm"],
          "fixed": ["f1", "env"]}


def _num(rng: random.Random, edge: float = 0.1, positive: bool = False) -> str:
    if rng.random() < edge:
        return rng.choice([x for x in EDGE_NUMBERS if not (positive and x.startswith("-"))])
    return rng.choice(["1", "2", "0.5", "3", "10", "25", "90", "150"] + ([] if positive else ["0", "-4"]))


#: actors a primitive takes (min, max) and whether env may be one
ACTORS = {"Support": (1, 3, True), "Press": (1, 3, False), "Grasp": (2, 3, True), "Search": (1, 1, False),
          "Insert": (1, 1, False), "Roll": (2, 2, False), "Pull": (1, 2, False), "Lift": (1, 2, False)}


def gen_task(rng: random.Random, c: Corpus | None = None) -> str:
    """A task file from scratch: declared fingers, faces, params, states with primitive
    actions, specs, motions, senses and guards, transitions and failures. Seven in ten
    are *clean* (dimensions agree, groups are disjoint, loops bounded, settings name the
    state's actions: most of them check clean and reach report and compile); the rest
    mix in mistakes and edge cases."""
    clean = rng.random() < 0.7
    edge = 0.02 if clean else 0.15
    fingers = [f"f{i + 1}" for i in range(rng.randint(2 if clean else 1, 4))]
    faces = [str(i + 1) for i in range(rng.randint(2 if clean else 1, 4))]
    states = [f"s{i + 1}" for i in range(rng.randint(1, 4))]
    fails = [f"fail{i + 1}" for i in range(rng.randint(1 if clean else 0, 2))]
    out = [f'task gen{rng.randrange(1000)} "generated"']
    michelman = rng.random() < 0.6
    if michelman:
        out.append('import "michelman"')
    if rng.random() < 0.3:
        out.append(f"plane {rng.choice(['xy', 'xz', 'yz'] + ([] if clean else ['xq']))}")
    if rng.random() < 0.2:
        out.append(f"scene {rng.choice(['towel_stack', 'childproof_bottle', 'nowhere'])}")
    out += [f"finger {f}" for f in fingers]
    normals = NORMALS[:6] if clean else NORMALS
    normal = {f: rng.choice(normals) for f in faces}
    out += [f"face {f} normal {normal[f]}" for f in faces]
    out += ["param f_a = 1.5 N", "param v_a = 20 mm/s", "param r_a = 12 mm"]
    if rng.random() < 0.2:
        out.append(f"initial {states[0] if clean else rng.choice(states)}")
    prims = list(PRIMS) if michelman else ["Support", "Press", "Grasp", "Search", "Insert"]
    if not clean:
        prims.append(rng.choice(["Flick", "Grasp", "Press"]))

    def actors(p: str, pool: list[str]) -> list[str]:
        lo, hi, env = ACTORS.get(p, (1, 3, True))
        cand = pool + (["env"] if env and rng.random() < 0.2 else [])
        k = rng.randint(min(lo, len(cand)), max(min(lo, len(cand)), min(hi, len(cand))))
        return rng.sample(cand, k) if clean else rng.sample(fingers + ["env"], rng.randint(1, min(3, len(fingers))))

    def action(pool: list[str]) -> tuple[str, str]:
        p = rng.choice(prims)
        if clean and ACTORS.get(p, (1,))[0] > len(pool):
            p = rng.choice(["Support", "Press"])
        who = actors(p, pool) or pool[:1]
        if clean:  # one face for all actors, or one per actor
            fs = rng.choice(faces) if rng.random() < 0.5 or len(who) == 1 else "".join(rng.choice(faces) for _ in who)
        else:
            fs = "".join(rng.sample(faces, rng.randint(1, min(2, len(faces)))))
        return f"{p}{fs}", f"{p}{fs}({', '.join(who)})"

    def quantity(dim: str) -> str:
        unit = {"force": "N", "length": "mm", "time": "s"}[dim]
        return f"{_num(rng, edge)} {unit}" if rng.random() < 0.7 else {"force": "f_a", "length": "r_a", "time": "0.5 s"}[dim]

    def expr(dim: str | None = None) -> str:
        f = rng.choice(fingers)
        if clean:
            dim = dim or rng.choice(["force", "length", "time"])
            return rng.choice({"force": [f"force({f}).{rng.choice('xyz')}", f"force({f}, {rng.choice(faces)})"],
                               "length": [f"position({f}).{rng.choice('xyz')}", f"width({f}, {rng.choice(fingers)})"],
                               "time": ["elapsed"]}[dim])
        return rng.choice([f"force({f}).{rng.choice('xyz')}", f"position({f}).{rng.choice('xyz')}",
                           f"force({f}, {rng.choice(faces)})", f"width({f}, {rng.choice(fingers)})",
                           f"{_num(rng, edge)} {rng.choice(['N', 'mm', 's'])}", "elapsed", "f_a", "x_s"])

    def cond() -> str:
        if clean:
            dim = rng.choice(["force", "length", "time"])
            a = f"{expr(dim)} {rng.choice(['>', '<', '>=', '<='])} {quantity(dim)}"
        else:
            a = f"{expr()} {rng.choice(['>', '<', '>=', '<=', '==', '!='])} {expr()}"
        r = rng.random()
        return a if r < 0.6 else (f"{a} and {cond()}" if r < 0.8 else (f"not {a}" if r < 0.9 else f"contact({rng.choice(fingers)})"))

    def motion(who: list[str]) -> str:
        f = rng.choice(who + ([] if clean else ["hand"]))
        speed = f" speed {_num(rng, edge, positive=clean)} mm/s" if rng.random() < 0.8 else ""
        guard = f" until {cond()}" if rng.random() < 0.4 else ""
        pt = lambda: rng.choice(["_", f"{_num(rng, edge)} mm", "-r_a"])  # noqa: E731
        return rng.choice([f"move {f} to ({pt()}, {pt()}, {pt()}){speed}{guard}",
                           f"move {f} by ({pt()}, {pt()}, {pt()}){speed}{guard}",
                           f"move {f} along {rng.choice(['+x', '-z', '+y'])}{speed}{guard}",
                           f"touch {f} on {rng.choice(faces)}{speed}{guard}", f"hold {f}"])

    def guard(k: int) -> str:
        ahead = states[k + 1:] + fails
        back = states[:k + 1]
        if clean:
            opts = [f"timeout {_num(rng, edge, positive=True)} s -> {rng.choice(fails)}", f"until {cond()}"]
            if ahead:
                opts.append(f"when {cond()} -> {rng.choice(ahead)}")
            opts.append(f"when {cond()} -> {rng.choice(back)} at most {rng.randint(1, 5)}")
            return rng.choice(opts)
        t = states + fails
        return rng.choice([f"timeout {_num(rng, edge)} s -> {rng.choice(t)}", f"until {cond()}",
                           f"when {cond()} -> {rng.choice(t)}" + (f" at most {rng.randint(1, 5)}" if rng.random() < 0.5 else ""),
                           f"then {rng.choice(states)}"])

    for k, s in enumerate(states):
        body, labels, free = [], [], list(fingers)
        if rng.random() < 0.9:
            groups = []
            rng.shuffle(free)
            for g in range(rng.randint(1, 2)):
                pool = free[: max(1, len(free) // 2)] if clean and g == 0 and len(free) > 1 else free
                acts = [action(pool) for _ in range(rng.randint(1, 2))]
                labels += [lab for lab, _ in acts]
                groups.append(", ".join(text for _, text in acts))
                if clean:
                    used = {a for _, text in acts for a in text[text.index("(") + 1:-1].split(", ")}
                    free = [f for f in free if f not in used]
                    if not free:
                        break
            body.append(" / ".join(groups) + (f" or {action(fingers)[1]}" if not clean and rng.random() < 0.15 else ""))
            if clean:  # a stroke or insertion direction across the face
                for lab in labels:
                    if lab.startswith(("Search", "Insert")):
                        n = normal[lab[6]]
                        d = "+x" if "1" not in n.split(",")[0] else "+y"
                        body.append(f"set {lab} {{\n        direction = {d}\n    }}")
        for _ in range(rng.randint(0, 2)):
            if clean and labels:
                lab = rng.choice(labels)
                keys = PRIMS.get(lab.rstrip("0123456789"), [])
                if not keys:
                    continue
            else:
                lab = rng.choice(prims) + (rng.choice(faces) if rng.random() < 0.5 else "")
                keys = PRIMS.get(lab.rstrip("0123456789")) or ["force"]
            key = rng.choice(keys)
            body.append(f"set {lab} {{\n        {key} = {rng.choice(VALUES.get(key, ['1 N']))}\n    }}")
        if rng.random() < 0.3:
            f = rng.choice(fingers)
            body.append(f"spec {{\n        {f}: x f(-{_num(rng, edge, positive=True)} N), z p, y i(stiffness = 20 N/mm)\n    }}")
        if rng.random() < 0.3:
            body.append(f"step st{rng.randrange(9)} {{\n        {motion(fingers)}\n        {motion(fingers)}\n    }}")
        elif rng.random() < 0.5:
            body.append(motion(fingers))
        if rng.random() < 0.4:
            body.append(f"sense x_s = {expr()}" + (f" at {rng.choice(['start', 'end'] + ([] if clean else ['middle']))}"
                                                  if rng.random() < 0.5 else ""))
        body += [guard(k) for _ in range(rng.randint(0, 2))]
        out.append(f'state {s} "a state" {{\n' + "\n".join("    " + b for b in body) + "\n}")
    for a, b in zip(states, states[1:]):
        if clean or rng.random() < 0.8:
            extra = f" at most {rng.randint(1, 9)}" if rng.random() < 0.2 else ""
            inner = f" {{\n    when {cond()}\n    {motion(fingers)}\n}}" if rng.random() < 0.4 else ""
            out.append(f"transition {a} -> {b}{extra}{inner}")
    out += [f'failure {f} "failed"' for f in fails]
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------------- stress inputs
#: comment lines that once cost exponential time (the line-continuation look-ahead)
def _comment_line(rng: random.Random) -> str:
    k = rng.randint(4, 40)
    return rng.choice(["# " * k, "#" * k, "# note" + " " * k, "#" + " #" * k + " ", "   " + "# " * k + "\t"])


def _param_chain(rng: random.Random) -> str:
    n = rng.choice([2, 50, 200, 400, 1200])
    kind = rng.choice(["backward", "forward", "cycle", "backward"])
    if kind == "forward":
        ps = ["param p0 = 1 N"] + [f"param p{i} = p{i - 1} + 1 N" for i in range(1, n + 1)]
    else:
        ps = [f"param p{i} = p{(i + 1) % n if kind == 'cycle' else i + 1} {rng.choice('+-')} {_num(rng, 0.2, True)} N" for i in range(n)]
        ps += [] if kind == "cycle" else [f"param p{n} = {_num(rng, 0.2, True)} N"]
    rng.shuffle(ps) if rng.random() < 0.2 else None
    return "\n".join(ps)


#: numbers and units out of range, and values that must be positive
HUGE = ["1e309", "1e308", "9e999", "1.8e308", "1e-400", "123456789e300"]
BAD_UNITS = ["mm^-400", "mm^400", "s^99999999999999999999", "N^13", "kN^-13", "(mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12*mm^12)"]
BAD_VALUES = ["-5 mm/s", "0 mm/s", "-1 s", "0 s", "-2 N", "0 N", "1 N / 0", "0 N / 0", "1e200 N * 1e200", "1e306 kN"]


def gen_stress(rng: random.Random, c: Corpus) -> str:
    """What an independent fuzzer found: comment banners (also with trailing spaces and
    CRLF), long parameter chains and cycles, huge numbers and exponents, values that must
    be positive, expressions nested past the limit, a lone surrogate; into a corpus file."""
    lines = rng.choice(c.texts).split("\n")
    for _ in range(rng.randint(1, 3)):
        what = rng.choice(["comment", "comment", "chain", "number", "unit", "value", "deep", "surrogate"])
        k = rng.randrange(len(lines) + 1)
        if what == "comment":
            lines.insert(k, _comment_line(rng))
        elif what == "chain":
            first = next((i for i, x in enumerate(lines) if x.startswith(("state ", "transition "))), len(lines))
            lines.insert(first, _param_chain(rng))
            press = next((i for i, x in enumerate(lines) if re.search(r"\bPress\d*\(", x)), None)
            if press is not None and rng.random() < 0.7:
                lines.insert(press + 1, "    set Press { force = p0 }")
        elif what in ("number", "unit", "value"):
            nums = [(i, m) for i, x in enumerate(lines) for m in re.finditer(r"\b[0-9]+(\.[0-9]*)?( ?(mm/s|mm|N|s|ms|deg))?\b", x)
                    if not x.lstrip().startswith("#")]
            if not nums:
                continue
            i, m = rng.choice(nums)
            if what == "number":
                new = rng.choice(HUGE) + (m.group(2) or "")
            elif what == "unit":
                new = m.group(0).split()[0] + " " + rng.choice(BAD_UNITS)
            else:
                new = rng.choice(BAD_VALUES)
            lines[i] = lines[i][: m.start()] + new + lines[i][m.end():]
        elif what == "deep":
            d = rng.choice([100, 118, 125, 140])
            lines.insert(k, "param deep = " + "(1 N + " * d + "1 N" + ")" * d)
        else:
            strings = [(i, x.index('"')) for i, x in enumerate(lines) if '"' in x]
            if strings:
                i, j = rng.choice(strings)
                lines[i] = lines[i][: j + 1] + rng.choice(["\ud800", "\udfff", "\udc80x"]) + lines[i][j + 1:]
    text = "\n".join(lines)
    return text.replace("\n", "\r\n") if rng.random() < 0.25 else text


# ---------------------------------------------------------------------- stories and hand profiles
def _names(text: str, what: str) -> list[str]:
    return re.findall(rf"^\s*{what}\s+([A-Za-z_][A-Za-z0-9_]*)", text, re.M)


def _nested(rng: random.Random, depth: int, leaf: str = "1.0") -> str:
    return "[" * depth + leaf + "]" * depth


def gen_story(rng: random.Random, task_text: str) -> bytes:
    """A story TOML for a task's dry run (`primdsl dryrun --story`): readings and search
    profiles of its states and fingers, with broken entries now and then (wrong lengths and
    types, unknown names, nan and inf, negative times, arrays nested deep, other encodings)."""
    states = _names(task_text, "state") or ["A"]
    fingers = _names(task_text, "finger") or ["f1"]
    bad = rng.random() < 0.6

    def value(good: str, *wrong: str) -> str:
        return rng.choice(wrong) if bad and wrong and rng.random() < 0.3 else good

    def force() -> str:
        return value(f"[{_f(rng)}, {_f(rng)}, {_f(rng)}]", "[1.0]", "[]", '"123"', "[nan, 0.0, 1.0]", "[inf, 0, 0]",
                     "[1e308, 1e308, 1e308]", "[1, 2, 3, 4]", _nested(rng, rng.choice([3, 50, 1000])), "true")

    out = [f'name = "{value("fuzz", "")}"', f'description = "{value("a generated story", "x" * 300)}"']
    for _ in range(rng.randint(0, 4)):
        out += ["", "[[reading]]", f'state = "{value(rng.choice(states), "nowhere", "")}"',
                f'finger = "{value(rng.choice(fingers), "f99", "env")}"', f"force = {force()}"]
        if rng.random() < 0.6:
            after = value(f"{rng.uniform(0, 2):.3f}", "-1.0", "nan", "inf", "1e308", '"soon"')
            out.append(f"after = {after}")
        if rng.random() < 0.4:
            out.append(f"visits = {value('[1]', '[0]', '[1.5]', '[-3]', '[]', '[1e20]')}")
    for _ in range(rng.randint(0, 2)):
        out += ["", "[[search]]", f'state = "{value(rng.choice(states), "nowhere")}"',
                f'finger = "{value(rng.choice(fingers), "f99")}"',
                f'axis = "{value(rng.choice("xyz"), "w", "")}"', f'stroke_axis = "{value(rng.choice("xyz"), "q")}"',
                "gaps_mm = " + value("[" + ", ".join(f"{rng.uniform(1, 40):.1f}" for _ in range(rng.randint(0, 3))) + "]",
                                     "[1e308]", "[nan]", "[-5.0]", '"1"', _nested(rng, 500)),
                "top_mm = " + value(f"{rng.uniform(20, 60):.1f}", "inf", "-1", '"top"')]
    text = "\n".join(out) + "\n"
    enc = rng.random()
    if bad and enc < 0.05:
        return text.encode("utf-16")
    if bad and enc < 0.1:
        return text.encode("utf-8") + bytes([0xFF, 0xFE, 0x80])
    if bad and enc < 0.15:
        return text.replace("fuzz", "f\u00fczz").encode("latin-1")
    return text.encode("utf-8")


def _f(rng: random.Random) -> str:
    return f"{rng.choice([0.0, 0.0, rng.uniform(-3, 3), rng.uniform(0, 10)]):.3f}"


PROFILES = sorted((ROOT / "hand_profiles").glob("*.toml"))


def gen_profile(rng: random.Random) -> bytes:
    """A hand profile: a shipped one with a few mutations (values of other types, keys
    dropped or doubled, arrays and `coupled` nested deep, other encodings)."""
    text = rng.choice(PROFILES).read_text(encoding="utf-8")
    lines = text.split("\n")
    for _ in range(rng.randint(1, 4)):
        k = rng.randrange(len(lines))
        line = lines[k]
        what = rng.random()
        if "=" in line and not line.lstrip().startswith("#") and what < 0.5:
            key = line.split("=", 1)[0]
            new = rng.choice(["true", "false", "-1", "0", "1e308", "nan", "inf", '""', '"x"', "[]", "{}",
                              _nested(rng, rng.choice([2, 100, 1000]), '"a"'), "3.5", "99999999999999999999"])
            lines[k] = f"{key}= {new}"
        elif what < 0.65:
            lines.insert(k, f"coupled = {_nested(rng, rng.choice([2, 500]), chr(34) + 'j' + chr(34))}")
        elif what < 0.8:
            del lines[k]
        elif what < 0.9:
            lines.insert(k, line)
        else:
            lines.insert(k, rng.choice(["[[finger]]", 'name = "extra"', "dof = true", "[arm]", "[[finger]]\nname = \"f1\""]))
    out = "\n".join(lines)
    return out.encode("utf-16") if rng.random() < 0.03 else out.encode("utf-8")


GENERATORS: dict[str, Callable[[random.Random, Corpus], str]] = {
    "generated": gen_task, "token": gen_token, "line": gen_line, "char": gen_char, "stress": gen_stress,
}
WEIGHTS = {"generated": 3, "token": 4, "line": 2, "char": 1, "stress": 1}


def input_of(seed: int, i: int, corpus: Corpus) -> tuple[str, str]:
    """(generator, text) of input i of seed `seed` (reproducible)."""
    rng = random.Random(f"{seed}:{i}")
    kind = rng.choices(list(WEIGHTS), weights=list(WEIGHTS.values()))[0]
    return kind, GENERATORS[kind](rng, corpus)
