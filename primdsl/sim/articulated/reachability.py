"""Reachability of a program on an MJCF hand (`check`): the program stepped with no physics
against the fingers' sampled reach, H004 where no palm position puts every finger's
target within it. How it decides: docs/articulated.md, "Reachability at compile time".
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from primdsl.diagnostics import Diagnostic, warning

TOLERANCE = 0.002  # m: conflicts smaller than this are not reported
EVERY = 10  # control periods between two checks


def _reach_backend(doc: Any, hand: str | Path, tip_sensors: bool):
    from primdsl.sim.run import plan
    from primdsl.sim.scenes import kit

    from .backend import ArticulatedBackend

    p = plan(doc, hand, tip_sensors=tip_sensors)
    if p.problem is not None or p.program is None or p.scene is None:
        return None, p
    k = kit(p.scene.name)
    joints = {f.name: f.joints for f in p.mapping.profile.fingers}
    be = ArticulatedBackend(k.make_scene(0), k.make_hand(p.spec), hand, joints, 0, tip_sensors=True,
                            plane=p.program.plane)
    return be, p


def check(doc: Any, hand: str | Path, *, tip_sensors: bool = True) -> list[Diagnostic]:
    """H004 diagnostics of `doc`'s program on the MJCF hand `hand` (see the module doc);
    none when the program cannot run on it (infeasible: reported by the lowering)."""
    from primdsl.backend import HAND
    from primdsl.runtime import ScriptedBackend, default_story, run_program

    be, p = _reach_backend(doc, hand, tip_sensors)
    if be is None:
        return []
    program = p.program
    fingers = [f.name for f in be.hand.fingers]
    # the bounding box of the sampled reach: a target outside it is out of reach for sure
    lo = {f: be.reach[f].min(axis=0).tolist() for f in be._fingers_list}
    hi = {f: be.reach[f].max(axis=0).tolist() for f in be._fingers_list}
    axes = [a for a in be.hand.arm_axes]
    start = {f.name: tuple(float(be.palm_home[k] + f.home[k]) for k in range(3)) for f in be.hand.fingers}
    start[HAND] = tuple(float(v) for v in be.palm_home)
    # the fingers as the run sees them (axes, tip radius, tip shape: a roll's arc follows it)
    infos = [f for f in be.fingers() if f.name != HAND]
    found: dict[tuple[str, str], tuple[float, list[str]]] = {}

    class _Probe(ScriptedBackend):
        def step(self) -> None:
            super().step()
            self._n = getattr(self, "_n", 0) + 1
            if self._n % EVERY:
                return
            h = self.pos[HAND]
            for k, a in enumerate("xyz"):
                if a not in axes:
                    continue
                low, high, who_low, who_high = -math.inf, math.inf, None, None
                for f in fingers:
                    cmd = self.commands.get((f, a))
                    if cmd is None or cmd.mode == "f" or (be.layout.plane and a not in be.layout.plane):
                        continue
                    t = self.pos[f][k] - h[k]
                    if t - hi[f][k] > low:
                        low, who_low = t - hi[f][k], f
                    if t - lo[f][k] < high:
                        high, who_high = t - lo[f][k], f
                missing = low - high
                if missing > TOLERANCE:
                    key = (self.state, a)
                    if missing > found.get(key, (0.0, []))[0]:
                        found[key] = (missing, sorted({who_low, who_high}))

    probe = _Probe(infos, default_story(program), start=start, hand=True)
    run_program(program, probe, max_time=600.0)
    out = []
    for (state, axis), (missing, who) in sorted(found.items()):
        st = program.names.get(state.split(".")[0]) if state else None
        out.append(warning("H004", f"'{state}': {' and '.join(who)} of {p.hand} cannot reach their targets together "
                                 f"along {axis}: {1000 * missing:.0f} mm missing (no palm position puts both in reach)",
                         st.span if st is not None else None,
                         help="move the fingers' targets closer along that axis, or map the task onto other fingers"))
    return out
