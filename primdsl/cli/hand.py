"""`primdsl hand import MODEL.xml [--root BODY] [-o PROFILE.toml]`: hand profiles from MuJoCo models;
`primdsl hand list`: the shipped profiles and the shipped MJCF hand models."""
from __future__ import annotations

import json
import re
from pathlib import Path

from .common import EXIT_OK, usage


def configure(h) -> None:
    hs = h.add_subparsers(dest="hand_command", metavar="COMMAND")
    imp = hs.add_parser("import", help="derive a hand profile (TOML) from a MuJoCo MJCF model")
    imp.add_argument("model", metavar="MODEL.xml")
    imp.add_argument("--root", metavar="BODY", help="import the subtree below this body (one hand of a robot)")
    imp.add_argument("-o", "--output", metavar="PROFILE.toml",
                     help="write the profile here (atomically; a directory: DIR/NAME.toml)")
    imp.set_defaults(func=run_import)
    ls = hs.add_parser("list", help="the shipped hand profiles and MJCF hand models")
    ls.add_argument("--format", choices=("text", "json"), default="text")
    ls.set_defaults(func=run_list)
    h.set_defaults(func=lambda args: usage(h))


def run_import(args) -> int:
    from primdsl.hands import hand_import_main

    return hand_import_main(args.model, Path(args.output) if args.output else None, root=args.root)


_LICENSE_NAMES = (("BSD 2-Clause", "BSD-2-Clause"), ("Apache License", "Apache-2.0"), ("MIT License", "MIT"),
                  ("BSD 3-Clause", "BSD-3-Clause"))


def _license(folder: Path) -> str:
    try:
        text = (folder / "LICENSE").read_text(encoding="utf-8", errors="replace")
    except OSError:
        return "no LICENSE file"
    head = text[:2000]
    for needle, spdx in _LICENSE_NAMES:
        if needle.lower() in head.lower():
            return spdx
    if "Redistribution and use in source and binary forms" in head:
        return "BSD-2-Clause" if "3." not in head else "BSD-3-Clause"
    return "see LICENSE"


def shipped_models() -> list[dict]:
    """Every shipped MJCF hand model (``hand_profiles/models/<folder>/<entry>.xml``): its
    path relative to the profiles directory, the model name, hinge/slide joint and actuator
    counts (read from the XML text: no mujoco import) and its licence."""
    from primdsl.hands import default_profiles_dir

    root = default_profiles_dir()
    out = []
    for xml in sorted((root / "models").glob("*/*.xml")):
        text = xml.read_text(encoding="utf-8", errors="replace")
        body = text.split("<worldbody", 1)[-1].split("</worldbody>", 1)[0]
        name = re.search(r'<mujoco\s+model="([^"]*)"', text)
        actuators = text.split("<actuator", 1)[1].split("</actuator>", 1)[0] if "<actuator" in text else ""
        out.append({
            "model": name.group(1) if name else xml.stem,
            "path": str(Path("hand_profiles") / xml.relative_to(root)),
            "file": str(xml),
            "joints": len(re.findall(r"<joint\b", body)),
            "actuators": len(re.findall(r"<(?:position|motor|general|velocity|intvelocity)\b", actuators)),
            "license": _license(xml.parent),
        })
    return out


def run_list(args) -> int:
    from primdsl.hands import default_profiles_dir, load_profiles

    profiles = load_profiles(default_profiles_dir())
    models = shipped_models()
    if args.format == "json":
        print(json.dumps({
            "profiles": [{"name": p.name, "title": p.title, "fingers": len(p.fingers),
                          "arm": p.arm is not None} for p in profiles.values()],
            "models": models}, indent=2))
        return EXIT_OK
    print(f"hand profiles ({len(profiles)}; --hand NAME, simulated on the idealised rig):")
    width = max((len(n) for n in profiles), default=0)
    for name, p in profiles.items():
        print(f"  {name:<{width}}  {p.title} ({len(p.fingers)} fingers)")
    print(f"hand models ({len(models)}; --hand PATH, simulated as articulated bodies):")
    width = max((len(m["path"]) for m in models), default=0)
    for m in models:
        print(f"  {m['path']:<{width}}  {m['model']}: {m['joints']} joints, {m['actuators']} actuators, {m['license']}")
    return EXIT_OK
