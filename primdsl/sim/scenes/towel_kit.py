"""The towel stack's kit for the trial runner (see `primdsl.sim.scenes.SceneKit`).

`make_scene(seed)` (with `PARAM_OVERRIDES`, for tests and benches), `make_hand(spec)` (the
scene's tips and homes per task finger), `truth` (ground truth for reports and tests,
never the program), `judge` (the scene's verdict, naming the program state where it went
wrong) and `plot` (the paper's Fig. 4). What each does, with the homes and the failure
classes, is in docs/models.md, "The towel stack's kit".
"""
from __future__ import annotations

import dataclasses
from typing import Any

from primdsl.lower import program as P
from primdsl.runtime.interpreter import RunResult
from primdsl.sim.hands import HandSpec
from primdsl.sim.scene import SimHand, Verdict
from primdsl.sim.scenes import Mark
from primdsl.sim.scenes.towel import FingerMap, TowelScene, sample_towel_params, towel_hand

NAME = "towel_stack"
VERDICT_SETTLE = 0.2
#: a towel lifted and lost is the cause, whatever the program did after it
OVERRIDES: frozenset[str] = frozenset({"slipped_on_lift"})
FIXED_HOME = (0.0, 0.0, -0.05)
MOVING_HOMES = {"f1": (0.03, 0.0, -0.06), "f2": (-0.03, 0.0, -0.06)}
_OTHER_HOME = (0.0, 0.03, -0.06)
PARKED_HOMES = ((0.0, 0.03, -0.06), (0.0, -0.03, -0.06), (0.0, 0.05, -0.06))
#: `TowelParams` fields replaced in every scene `make_scene` builds (tests, benches)
PARAM_OVERRIDES: dict[str, Any] = {}


def make_scene(seed: int) -> TowelScene:
    params = sample_towel_params(seed)
    if PARAM_OVERRIDES:
        params = dataclasses.replace(params, **PARAM_OVERRIDES)
    return TowelScene(params)


def make_hand(spec: HandSpec) -> SimHand:
    maps, homes = [], {}
    for mf in spec.fingers:
        maps.append(FingerMap(mf.task, mf.hand_finger, mf.axes, mf.force_sensing, mf.max_force))
        homes[mf.hand_finger] = FIXED_HOME if not mf.axes else MOVING_HOMES.get(mf.task, _OTHER_HOME)
    taken = {mf.task for mf in spec.fingers}
    unused = {(u.hand_finger if u.hand_finger not in taken else f"{u.hand_finger}_parked"):
              PARKED_HOMES[k % len(PARKED_HOMES)] for k, u in enumerate(spec.unused)}
    return towel_hand(spec.name, maps, homes, unused, arm_axes=spec.arm_axes or ("x", "y", "z"))


def truth(scene: TowelScene, backend: Any) -> dict[str, Any]:
    """Now: the top towel's rise and the largest lower-towel displacement so far; and
    from the settled stack: its back edge, top and the top towel's gap (task frame)."""
    ref = scene.truth()
    return {"top_rise": scene.top_rise(backend.data), "lower_moved_max": scene.lower_moved_max,
            "top_shift": scene.top_shift(backend.data), "back_x": ref["back_x"], "top_z": ref["top_z"], "top_gap_z": ref["top_gap_z"]}


def judge(scene: TowelScene, backend: Any, program: P.Program, result: RunResult, marks: list[Mark]) -> Verdict:
    v = scene.verdict(backend.model, backend.data)
    if v.success or not marks:
        return v
    when, what = None, ""
    if v.failure == "lower_towels_moved":
        when, what = scene.moved_at, "it moved while the program was in"
    elif v.failure == "slipped_on_lift":
        when, what = scene.lost_at, "the towel was lost in"
    elif v.failure == "not_lifted" and result.success and scene.peak_at is not None:
        # the program lifted, the towel did not come: it slipped as the lift began
        v = dataclasses.replace(v, failure="slipped_on_lift",
                                detail=f"{v.detail}: it slipped from the fingers at once")
        when, what = scene.peak_at, "the lift began in"
    if when is None:
        return v
    t = when - (float(backend.data.time) - backend.time())  # physics time -> program time
    name = next((m.state for m in reversed(marks) if m.t <= t + 1e-9), marks[0].state)
    st = program.names.get(name) if program is not None else None
    line = f" ({st.span})" if st is not None and st.span else ""
    return dataclasses.replace(v, detail=f"{v.detail}; {what} {name}{line}")


# ---------------------------------------------------------------------- Fig. 4
def search_stroke(trial: Any, program: P.Program | None) -> dict[str, Any] | None:
    """The Search stroke of a recorded trial: per tick of the search state, time, finger
    displacement from the stroke's start (x, z) and the contact force into the face,
    with the detected gaps (the program's detector and parameters) and the truth."""
    s = trial.series
    if not s or program is None:
        return None
    state = next((st for st in program.states if any(a.kind == "search" for a in st.activities)), None)
    if state is None:
        return None
    act = next(a for a in state.activities if a.kind == "search")
    idx = [i for i, name in enumerate(s["state"]) if name == state.name]
    if len(idx) < 3:
        return None
    from primdsl.patterns import detect_gaps

    axes = "xyz"
    ni, si = axes.index(act.axis), axes.index(act.stroke_axis or "z")
    pos = [s["position"][act.finger][i] for i in idx]
    frc = [s["force"][act.finger][i] for i in idx]
    st_into = state.fingers[act.finger][act.axis]
    into = -1.0 if isinstance(st_into.force, P.Const) and st_into.force.value < 0 else 1.0
    normal = [p[ni] for p in pos]
    stroke = [p[si] for p in pos]
    force = [f[ni] * into for f in frc]
    kw = {k: act.params[k] for k in ("smooth", "prominence", "merge", "min_rise", "climb") if act.params.get(k)}
    res = detect_gaps(stroke, force, **kw)
    t0 = s["t"][idx[0]]
    truth = trial.marks[0].truth if trial.marks else {}
    return {"t": [s["t"][i] - t0 for i in idx], "normal": [v - normal[0] for v in normal],
            "stroke": [v - stroke[0] for v in stroke], "stroke0": stroke[0], "force": force,
            "gaps": list(res.gaps), "dips": list(res.dips), "grid": list(res.grid), "smoothed": list(res.smoothed),
            "true_gap": truth.get("top_gap_z"), "axis": act.axis, "stroke_axis": act.stroke_axis or "z",
            "finger": act.finger, "state": state.name}


def plot(fig: Any, trials: list[Any], summary: Any) -> None:
    """Fig. 4 of Nagata & Yamanobe for the first recorded trial: (a) finger displacement
    from the stroke's starting point over time, (b) the contact force over time, the
    moments the finger passed the detected gaps marked, (c) the force over the stroke
    with the detected gaps, the one the program took and the ground truth; (d) the gap
    the program took against the truth, every trial."""
    from primdsl.sim.plot import first_series

    prog = getattr(summary, "program", None)
    (a1, a3), (a2, a4) = fig.subplots(2, 2)
    tr = first_series(trials)
    s = search_stroke(tr, prog) if tr is not None else None
    if s is None:
        a1.text(0.5, 0.5, "no recorded Search stroke", ha="center", va="center")
    else:
        mm = 1e3
        a1.plot(s["t"], [v * mm for v in s["stroke"]], lw=0.9, label=f"{s['stroke_axis']} (stroke)")
        a1.plot(s["t"], [v * mm for v in s["normal"]], lw=0.9, label=f"{s['axis']} (into the face)")
        a1.set_ylabel("displacement (mm)")
        a1.set_title(f"seed {tr.seed}: {s['finger']} in {s['state']}, from the stroke's start", fontsize=9)
        a1.legend(loc="upper left", fontsize=7)
        a2.plot(s["t"], s["force"], lw=0.6, color="k")
        top = s["gaps"][-1] if s["gaps"] else None
        for g in s["gaps"]:  # the moment the finger passed each gap
            k = next((i for i, z in enumerate(s["stroke"]) if z + s["stroke0"] >= g), None)
            if k is not None:
                a2.axvline(s["t"][k], color="tab:red" if g == top else "tab:orange", lw=0.9,
                           ls="-" if g == top else "--")
        a2.set_xlabel("time (s)")
        a2.set_ylabel(f"contact force {s['axis']} (N)")
        a2.set_title("contact force while finger 2 strokes the back side\n(lines: where it passed a concave; red: the last)",
                     fontsize=9)
        z = [(v + s["stroke0"]) * mm for v in s["stroke"]]
        a3.plot(z, s["force"], lw=0.4, color="0.6", label="force")
        if s["grid"]:
            a3.plot([v * mm for v in s["grid"]], s["smoothed"], lw=1.0, color="k", label="smoothed")
        for g in s["gaps"]:
            a3.axvline(g * mm, color="tab:red" if g == top else "tab:orange", lw=1.0,
                       ls="-" if g == top else "--", label="top gap (detected)" if g == top else None)
        if s["true_gap"] is not None:
            a3.axvline(s["true_gap"] * mm, color="tab:green", lw=1.0, ls=":", label="top gap (truth)")
        a3.set_xlabel(f"stroke position {s['stroke_axis']} (mm, task frame)")
        a3.set_ylabel("contact force (N)")
        a3.legend(loc="upper right", fontsize=7)
        a3.set_title("force over the stroke: a concavo-convex pattern, the concaves are\n"
                     "the gaps; the last is the gap between the top and lower towels", fontsize=9)
    xs, ys, ok = [], [], []
    for t in trials:
        gap, true = t.values.get("gap_z"), (t.marks[0].truth.get("top_gap_z") if t.marks else None)
        if gap is not None and true is not None:
            xs.append(true * 1e3)
            ys.append((gap - true) * 1e3)
            ok.append(t.success)
    a4.scatter(xs, ys, s=10, c=["tab:green" if k else "tab:red" for k in ok])
    a4.axhline(0.0, color="k", lw=0.6)
    a4.set_xlabel("true top gap z (mm)")
    a4.set_ylabel("gap found - truth (mm)")
    a4.set_title(f"the gap the program took, {len(xs)} trials (red: failed)", fontsize=9)
