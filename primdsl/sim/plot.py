"""Figures of ``primdsl run --plot``: matplotlib, imported only when a figure is asked for.

Structure: `save_plot(path, summary)` makes a figure and hands it to the scene kit's
``plot(fig, trials, summary)`` (a kit function beside ``judge``; the cap's draws the
lift-test forces, the towel's will draw the paper's Fig. 4). A kit without one gets
`plot_forces`: the first recorded trial's fingertip forces with the program states
marked. Trials carry what a kit plots: `TrialResult.series` (per tick, for the first
trial: ``t``, ``state``, per finger ``force`` and ``position`` as (x, y, z) tuples),
`TrialResult.marks` (state entries with ground truth and sensed values) and, for the
cap, `TrialResult.lift_tests`.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def have_matplotlib() -> bool:
    """Whether the ``[plot]`` extra (matplotlib) is installed."""
    import importlib.util

    return importlib.util.find_spec("matplotlib") is not None


def _figure(summary: Any, kind: str, width: float, height: float) -> Any:
    from primdsl.sim.scenes import kit

    plt = _pyplot()
    fig = plt.figure(figsize=(width, height), layout="constrained")
    if kind == "scene":
        draw = getattr(kit(summary.scene), "plot", None) or plot_forces
        draw(fig, summary.results, summary)
        n, ok = summary.trials, summary.successes
        fig.suptitle(f"{summary.task} on {summary.hand}: {ok}/{n} succeeded", fontsize=11)
    else:
        plot_forces(fig, summary.results, summary)
        tr = first_series(summary.results)
        if tr is not None:
            fig.suptitle(f"{summary.task} on {summary.hand}, seed {tr.seed}: fingertip forces", fontsize=11)
    return fig


def save_plot(path: str | Path, summary: Any, *, width: float = 9.0, height: float = 7.0) -> Path:
    """Draw the summary's trials with its scene kit's plot and write `path` (PNG, SVG, PDF
    by suffix). Returns the path."""
    fig = _figure(summary, "scene", width, height)
    out = Path(path)
    fig.savefig(out, dpi=120)
    _pyplot().close(fig)
    return out


def figure_png(summary: Any, kind: str = "scene", *, width: float = 11.0, height: float = 7.5) -> bytes:
    """A figure of the summary as PNG bytes: ``scene`` (the scene kit's plot, as `save_plot`)
    or ``trace`` (`plot_forces`: the recorded trial's fingertip forces over time)."""
    import io

    fig = _figure(summary, kind, width, height)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    _pyplot().close(fig)
    return buf.getvalue()


def state_spans(marks: list[Any], t_end: float) -> list[tuple[float, float, str]]:
    """(start, end, state) of each state entry of a trial's marks."""
    out = []
    for m0, m1 in zip(marks, [*marks[1:], None]):
        out.append((m0.t, m1.t if m1 is not None else t_end, m0.state))
    return out


def first_series(trials: list[Any]) -> Any:
    """The first trial with a recorded series, or None."""
    return next((t for t in trials if t.series), None)


def plot_forces(fig: Any, trials: list[Any], summary: Any) -> None:
    """Fallback: per finger the force components over time, states as alternating bands."""
    tr = first_series(trials)
    if tr is None:
        ax = fig.subplots()
        ax.text(0.5, 0.5, "no recorded trial", ha="center", va="center")
        return
    s = tr.series
    axes = fig.subplots(len(s["fingers"]), 1, sharex=True, squeeze=False)[:, 0]
    for ax, f in zip(axes, s["fingers"]):
        for i, name in enumerate("xyz"):
            ax.plot(s["t"], [v[i] for v in s["force"][f]], lw=0.7, label=f"f{name}")
        spans = state_spans(tr.marks, s["t"][-1] if s["t"] else 0.0)
        for k, (a, b, name) in enumerate(spans):
            if k % 2:
                ax.axvspan(a, b, color="0.9", lw=0)
            if ax is axes[0] and len(spans) <= 24:  # the states' names over the top panel
                ax.text((a + b) / 2, 1.01, name, transform=ax.get_xaxis_transform(), ha="center", va="bottom",
                        fontsize=6, rotation=60)
        ax.set_ylabel(f"{f} force (N)")
        ax.legend(loc="upper right", fontsize=7)
    axes[-1].set_xlabel("time (s)")
