"""The child-proof bottle's kit for the trial runner (see `primdsl.sim.scenes.SceneKit`).

`make_scene(seed)`, `make_hand(spec)` (two side pads on the mapped fingers), `truth` (the
mechanism's ground truth), `judge` (the scene's verdict, or ``reported_free_while_threaded``
when the program took its free exit while the cap was not free) and `plot`. What each
does, and how the free exit is found in the program, is in docs/models.md, "The
child-proof bottle's kit".
"""
from __future__ import annotations

import math
from typing import Any

from primdsl.lower import program as P
from primdsl.runtime.interpreter import RunResult
from primdsl.sim.hands import HandSpec
from primdsl.sim.scene import SimFinger, SimHand, Verdict
from primdsl.sim.scenes import Mark
from primdsl.sim.scenes.cap import (
    OPEN_Y,
    PAD_HALF_LENGTH,
    PAD_RADIUS,
    PAD_Z,
    PALM_HEIGHT,
    ROLL_X,
    CapScene,
    CapStage,
    sample_cap_params,
)

NAME = "childproof_bottle"
VERDICT_SETTLE = 0.2  # s of holding the last setpoints before the verdict
OVERRIDES = frozenset({"reported_free_while_threaded"})
DEFAULT_MAX_FORCE = 20.0  # N, actuator limit of a pad whose profile gives none
PAD_TRAVEL = 0.06  # m either side of home


def make_scene(seed: int) -> CapScene:
    return CapScene(sample_cap_params(seed))


def make_hand(spec: HandSpec) -> SimHand:
    """Two side pads, the first task finger at -y, the second at +y (see module doc)."""
    if len(spec.fingers) != 2:
        raise ValueError(f"the child-proof bottle is grasped by two fingers; the task maps {len(spec.fingers)}")
    dz = PAD_Z - PALM_HEIGHT
    out = []
    for side, mf in zip((-1.0, 1.0), spec.fingers):
        out.append(SimFinger(
            name=mf.task, hand_finger=mf.hand_finger, axes=mf.axes,
            home=(side * ROLL_X, side * OPEN_Y, dz), force_sensing=mf.force_sensing,
            tip="capsule", tip_size=(PAD_RADIUS, PAD_HALF_LENGTH), tip_axis="x",
            friction=spec.friction if spec.friction is not None else 1.0,
            max_force=mf.max_force if mf.max_force is not None else DEFAULT_MAX_FORCE,
            travel=PAD_TRAVEL,
        ))
    return SimHand(name=spec.name, fingers=tuple(out), arm_axes=spec.arm_axes,
                   palm_home=(0.0, 0.0, PALM_HEIGHT))


def truth(scene: CapScene, backend: Any) -> dict[str, Any]:
    d = backend.data
    return {"stage": scene.stage.value, "height": scene.cap_height(d),
            "turns": scene.cap_angle(d) / (2 * math.pi)}


def lift_tests(program: P.Program) -> dict[str, set[str]]:
    """Lift-test state -> the targets of its free (unbounded) exits; see module doc."""
    out: dict[str, set[str]] = {}
    for st in program.states:
        exits = [g for g in st.guards if g.kind == "exit"]
        if any(g.bound is not None for g in exits) and any(g.bound is None for g in exits):
            out[st.name] = {g.target for g in exits if g.bound is None}
    return out


def _sensed_names(c: Any) -> set[str]:
    """Names of the sensed values a condition or expression reads."""
    if isinstance(c, P.Sensed):
        return {c.name}
    out: set[str] = set()
    for attr in ("left", "right", "expr", "item"):
        sub = getattr(c, attr, None)
        if sub is not None:
            out |= _sensed_names(sub)
    for attr in ("items", "args"):
        for sub in getattr(c, attr, ()) or ():
            out |= _sensed_names(sub)
    return out


def lift_test_log(program: P.Program, marks: list[Mark]) -> list[dict[str, Any]]:
    """One entry per lift test decided: when, whether the program said free, the
    ground-truth stage then, and the sensed values its exits compare (e.g. ``f_rise``)."""
    tests = lift_tests(program)
    used = {st.name: set().union(*(_sensed_names(g.cond) for g in st.guards if g.kind == "exit"))
            for st in program.states if st.name in tests}
    log = []
    for prev, cur in zip(marks, marks[1:]):
        if prev.state in tests:
            log.append({"t": cur.t, "free": cur.state in tests[prev.state], "stage": cur.truth.get("stage"),
                        "values": {k: v for k, v in cur.values.items() if k in used[prev.state]}})
    return log


def judge(scene: CapScene, backend: Any, program: P.Program, result: RunResult, marks: list[Mark]) -> Verdict:
    v = scene.verdict(backend.model, backend.data)
    log = lift_test_log(program, marks)
    v.measures["lift_tests"] = float(len(log))
    wrong = [e for e in log if e["free"] and e["stage"] != CapStage.FREE.value]
    if wrong:
        e = wrong[0]
        return Verdict(False, "reported_free_while_threaded", v.measures,
                       f"the program took its free exit at {e['t']:.3f} s while the cap was {e['stage']}")
    return v


def plot(fig: Any, trials: list[Any], summary: Any) -> None:
    """Two panels: the summed z force the pads apply over the first recorded trial, lift
    tests shaded; and every trial's lift-test rise (``f_rise``) per cycle, coloured by the
    ground-truth stage at the decision, with the task's threshold ``f_free``."""
    from primdsl.sim.plot import first_series, state_spans

    ax1, ax2 = fig.subplots(2, 1)
    tr = first_series(trials)
    tests = lift_tests_of(summary)
    if tr is not None:
        s = tr.series
        fz = [sum(s["force"][f][i][2] for f in s["fingers"]) for i in range(len(s["t"]))]
        ax1.plot(s["t"], fz, lw=0.6, color="k")
        for a, b, name in state_spans(tr.marks, s["t"][-1] if s["t"] else 0.0):
            if name in tests:
                ax1.axvspan(a, b, color="tab:orange", alpha=0.35, lw=0)
        ax1.set_xlabel("time (s)")
        ax1.set_ylabel("sum of pad z forces (N)")
        ax1.set_title(f"seed {tr.seed}: z force the pads apply (+ up); lift tests shaded", fontsize=9)
    for colour, stage in (("tab:red", "threaded"), ("tab:green", "free")):
        xs, ys = [], []
        for t in trials:
            for k, e in enumerate(t.lift_tests, 1):
                val = e["values"].get("f_rise")
                if val is not None and (e["stage"] == "free") == (stage == "free"):
                    xs.append(k)
                    ys.append(val)
        ax2.scatter(xs, ys, c=colour, s=9, label=f"cap {stage} (ground truth)")
    thr = summary.params.get("f_free")
    if isinstance(thr, float):
        ax2.axhline(thr, color="k", ls="--", lw=0.8, label=f"f_free = {thr:g} N")
    ax2.legend(loc="upper right", fontsize=7)
    ax2.set_xlabel("lift test of the trial")
    ax2.set_ylabel("f_rise (N)")
    ax2.set_title("lift-test force rise, every trial", fontsize=9)


def lift_tests_of(summary: Any) -> set[str]:
    """Names of the lift-test states of the summary's program (empty when it has none)."""
    prog = getattr(summary, "program", None)
    return set(lift_tests(prog)) if prog is not None else set()
