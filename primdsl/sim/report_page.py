"""The report page of a run: ``primdsl run --out DIR`` writes ``DIR/report.html``.

One self-contained HTML file (images inline, no script, nothing fetched): the summary, the
failure classes with an example trial each, the scene's figure and the recorded trial's
trace. Figures need matplotlib (the ``[plot]`` extra); without it the page says so in
their place. What the page shows and which still goes with which trial:
docs/reliability.md, "Trial sweeps" (`report.html`).
"""
from __future__ import annotations

import base64
import inspect
import io
import re
from html import escape
from pathlib import Path
from .run import Summary, TrialResult, wilson

CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; margin: 2em auto;
       max-width: 78em; padding: 0 1.5em; color: #222; line-height: 1.45; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; } h2 { font-size: 1.15em; margin-top: 1.8em; }
code, .mono { font-family: "DejaVu Sans Mono", Menlo, Consolas, monospace; font-size: 0.92em; }
table { border-collapse: collapse; margin: 0.6em 0; width: 100%; }
th, td { border: 1px solid #bbb; padding: 0.3em 0.7em; text-align: left; vertical-align: top; }
th { background: #f3f1ea; }
td.n { text-align: right; white-space: nowrap; }
.big { font-size: 1.25em; } .muted { color: #666; }
.ok { color: #1b7a2e; font-weight: bold; } .bad { color: #b22222; font-weight: bold; }
figure { margin: 1em 0; } figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { color: #555; font-size: 0.92em; margin-top: 0.3em; }
.stills { display: grid; grid-template-columns: repeat(auto-fill, minmax(15em, 1fr)); gap: 0.8em; }
.stills figure { margin: 0; } img.thumb { width: 100%; height: auto; border: 1px solid #ddd; }
img.still { max-width: 24em; height: auto; border: 1px solid #ddd; display: block; margin-top: 0.4em; }
"""

_IMAGE = (".png", ".jpg", ".jpeg")
MAX_STILLS = 16  # stills of the captured trial on the page (the verdict's always among them)


def _e(text: object) -> str:
    return escape(str(text), quote=True)


def _data_uri(data: bytes, kind: str = "png") -> str:
    return f"data:image/{kind};base64," + base64.b64encode(data).decode("ascii")


def _pct(x: float) -> str:
    return f"{100 * x:.1f} %"


def find_still(stills: str | Path | None, seed: int) -> Path | None:
    """The still of a trial in the stills folder: the first image whose name holds its seed."""
    if stills is None or not Path(stills).is_dir():
        return None
    pat = re.compile(rf"(?<!\d)0*{seed}(?!\d)")
    for p in sorted(Path(stills).iterdir()):
        if p.suffix.lower() in _IMAGE and pat.search(p.stem):
            return p
    return None


def _figures(summary: Summary) -> tuple[str | None, str | None, str]:
    """(scene figure PNG URI, trace PNG URI, why none) of the summary's recorded trial."""
    try:
        from .plot import figure_png
    except ImportError:  # pragma: no cover - plot.py imports matplotlib lazily
        return None, None, "no figures: matplotlib is not installed (pip install 'primdsl[plot]')"
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return None, None, "no figures: matplotlib is not installed (pip install 'primdsl[plot]')"
    scene = _data_uri(figure_png(summary, "scene"))
    trace = _data_uri(figure_png(summary, "trace"))
    return scene, trace, ""


def _scene_caption(summary: Summary) -> str:
    from .scenes import kit

    draw = getattr(kit(summary.scene), "plot", None)
    doc = inspect.getdoc(draw) if draw is not None else ""
    if not doc:
        from .plot import plot_forces

        doc = inspect.getdoc(plot_forces) or ""
    return " ".join(doc.split("\n\n")[0].replace("``", "").split())


def _captured(summary: Summary) -> list[dict]:
    """The stills the run captured of its first trial (`Summary.frames`), those on disk."""
    frames = getattr(summary, "frames", None) or {}
    return [st for st in frames.get("stills") or [] if Path(st.get("path", "")).is_file()]


def _img(path: Path, cls: str, alt: str) -> str:
    kind = "jpeg" if path.suffix.lower() in (".jpg", ".jpeg") else "png"
    return f'<img class="{cls}" alt="{_e(alt)}" src="{_data_uri(path.read_bytes(), kind)}">'


def _example(r: TrialResult, stills: str | Path | None, summary: Summary) -> str:
    parts = [f"seed <b>{r.seed}</b>"]
    if r.state:
        parts.append(f"in state <code>{_e(r.state)}</code>")
    if r.where:
        parts.append(f"at <code>{_e(r.where)}</code>")
    text = ", ".join(parts)
    if r.detail:
        text += f": {_e(r.detail)}"
    if r.physics and r.physics != r.failure:
        text += f" <span class='muted'>(the physics: {_e(r.physics)})</span>"
    captured = _captured(summary)
    still = None
    if captured and summary.results and r.seed == summary.results[0].seed:
        still = Path(captured[-1]["path"])  # the verdict's still of the captured trial
    still = still or find_still(stills, r.seed)
    if still is not None:
        text += _img(still, "still", f"still of seed {r.seed}")
    return text


def report_html(summary: Summary, *, stills: str | Path | None = None) -> str:
    """The report page of a run as one HTML document."""
    n, k = summary.trials, summary.successes
    lo, hi = wilson(k, n)
    seeds = [r.seed for r in summary.results]
    span = f"seed {seeds[0]}" if len(seeds) == 1 else f"seeds {min(seeds)}-{max(seeds)}" if seeds else "no trials"
    title = f"{summary.task} on {summary.hand}"
    out = ["<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
           '<meta name="viewport" content="width=device-width, initial-scale=1">',
           f"<title>primdsl run: {_e(title)}</title>", f"<style>{CSS}</style>", "</head>", "<body>",
           f"<h1>{_e(summary.task)} on {_e(summary.hand)}</h1>",
           f"<p class='muted'>scene {_e(summary.scene)}, {_e(span)}, faults {_e(summary.faults or 'none')}, "
           f"{summary.jobs} job{'s' if summary.jobs != 1 else ''}</p>",
           "<h2>Summary</h2>",
           f"<p class='big' id='summary'><span class='{'ok' if k == n else 'bad'}'>{k}/{n} succeeded</span> = "
           f"{_pct(k / n if n else 0.0)} <span class='muted'>(95 % Wilson interval {_pct(lo)} - {_pct(hi)})</span></p>",
           f"<p>per trial: simulated {summary.mean('sim_s'):.2f} s, wall {summary.mean('wall_s'):.2f} s"
           + (f"; the sweep took {summary.elapsed:.1f} s" if summary.elapsed else "") + "</p>",
           "<h2>Failures</h2>"]
    fails = summary.failures
    if not fails:
        out.append("<p>none</p>")
    else:
        out += ["<table id='failures'>", "<thead><tr><th>class</th><th>trials</th><th>share</th><th>seeds</th>"
                "<th>one example</th></tr></thead>", "<tbody>"]
        for cls, count in fails.items():
            rs = [r for r in summary.results if not r.success and r.failure == cls]
            shown = ", ".join(str(r.seed) for r in rs[:12]) + (", ..." if len(rs) > 12 else "")
            out.append(f"<tr><td><code>{_e(cls)}</code></td><td class='n'>{count}</td><td class='n'>{_pct(count / n)}</td>"
                       f"<td>{_e(shown)}</td><td>{_example(rs[0], stills, summary)}</td></tr>")
        out += ["</tbody>", "</table>"]
    scene, trace, why = _figures(summary)
    recorded = next((r for r in summary.results if r.series), None)
    out.append("<h2>The scene's figure</h2>")
    if scene:
        out.append(f'<figure><img id="scene-figure" alt="the figure of scene {_e(summary.scene)}" src="{scene}">'
                   f"<figcaption>{_e(_scene_caption(summary))}</figcaption></figure>")
    else:
        out.append(f"<p class='muted'>{_e(why)}</p>")
    out.append(f"<h2>Trace of seed {recorded.seed}</h2>" if recorded is not None else "<h2>Trace</h2>")
    if trace and recorded is not None:
        out.append(f'<figure><img id="trace" alt="the trace of seed {recorded.seed}" src="{trace}">'
                   "<figcaption>What the fingertips sensed over the trial: the force on each finger, per axis of "
                   "the task frame; the program's states as alternating bands.</figcaption></figure>")
    elif recorded is None:
        out.append("<p class='muted'>no trial was recorded</p>")
    else:
        out.append(f"<p class='muted'>{_e(why)}</p>")
    captured = _captured(summary)
    if captured:
        first = summary.results[0].seed if summary.results else 0
        shown = captured if len(captured) <= MAX_STILLS else captured[:MAX_STILLS - 1] + captured[-1:]
        out += [f"<h2>Stills of seed {first}</h2>", '<div class="stills">']
        for st in shown:
            out.append(f"<figure>{_img(Path(st['path']), 'thumb', 'still at ' + str(st.get('state')))}"
                       f"<figcaption>{_e(st.get('state'))}, {float(st.get('t', 0.0)):.2f} s</figcaption></figure>")
        out.append("</div>")
        if len(captured) > len(shown):
            out.append(f"<p class='muted'>{len(captured) - len(shown)} more stills in the stills folder</p>")
    out += ["</body>", "</html>"]
    return "\n".join(out) + "\n"


def write_report(out: str | Path, summary: Summary, *, stills: str | Path | None = None) -> Path:
    """Write ``report.html`` into the folder `out` (created); returns its path."""
    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)
    path = d / "report.html"
    path.write_text(report_html(summary, stills=stills), encoding="utf-8")
    return path

