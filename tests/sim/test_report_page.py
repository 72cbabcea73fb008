"""`primdsl run --out DIR` writes DIR/report.html: the summary with its Wilson interval, the
failure classes with an example each (state, location, still), the scene's figure and a
trace, in one self-contained file. Short trials: the cap task with its regrasp loop bounded
at 1 fails at the second test of the threads."""
from __future__ import annotations

import base64
import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

from primdsl.cli import main
from primdsl.sim import plot
from primdsl.sim.report_page import write_report
from primdsl.sim.run import plan, wilson
from primdsl.sim.sweep import run_trials

pytestmark = pytest.mark.sim
ROOT = Path(__file__).resolve().parents[2]
TASK = ROOT / "tasks" / "childproof_cap.prim"
UTAH = str(ROOT / "hand_profiles" / "utah_mit.toml")
# a 1x1 PNG, the still of seed 4
PNG = base64.b64decode("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8DwHwAFBQIAX8jx0gAAAABJRU5ErkJggg==")


class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.imgs: list[dict] = []
        self.links: list[str] = []
        self.text: list[str] = []
        self.tags: set[str] = set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.add(tag)
        if tag == "img":
            self.imgs.append(a)
        self.links += [v for k, v in attrs if k in ("href", "src") and v and not v.startswith("data:")]

    def handle_data(self, data):
        self.text.append(data)


def test_report_page(tmp_path):
    task = tmp_path / "cap_bound1.prim"
    task.write_text(TASK.read_text(encoding="utf-8").replace("at most 16", "at most 1"), encoding="utf-8")
    stills = tmp_path / "stills"
    stills.mkdir()
    (stills / "seed_4.png").write_bytes(PNG)
    (stills / "seed_14.png").write_bytes(b"not this one")
    summary = run_trials(plan(task, UTAH), 4, 2, record="first")
    html = write_report(tmp_path / "out", summary, stills=stills).read_text(encoding="utf-8")
    page = _Page()
    page.feed(html)
    text = " ".join(page.text)
    assert page.links == [] and "script" not in page.tags  # self-contained: nothing to fetch, nothing to run
    lo, hi = wilson(0, 2)
    assert f"0/2 succeeded" in text and f"95 % Wilson interval {100 * lo:.1f} % - {100 * hi:.1f} %" in text
    # the failure class, with the first failing seed's state and source location
    row = re.search(r"<tr><td><code>(\w+)</code></td><td class='n'>2</td>.*?</tr>", html, re.S)
    assert row is not None, html[:2000]
    assert "seed <b>4</b>" in row.group(0) and "in state <code>" in row.group(0)
    assert re.search(r"at <code>[^<]*cap_bound1\.prim:\d+:\d+</code>", row.group(0))
    still = [i for i in page.imgs if i.get("class") == "still"]
    assert len(still) == 1 and still[0]["src"] == "data:image/png;base64," + base64.b64encode(PNG).decode()
    # the scene's figure and the recorded seed's trace, inline PNGs
    figs = {i.get("id"): i["src"] for i in page.imgs if i.get("id")}
    assert set(figs) == {"scene-figure", "trace"} and "Trace of seed 4" in text
    for src in figs.values():
        assert base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_without_matplotlib_is_a_hint(monkeypatch, capsys):
    monkeypatch.setattr(plot, "have_matplotlib", lambda: False)
    code = main(["run", str(TASK), "--hand", UTAH, "--plot", "x.png"])
    err = capsys.readouterr().err
    assert code == 2 and err.strip().count("\n") == 0 and "pip install 'primdsl[plot]'" in err


def test_run_out_writes_the_page(tmp_path, capsys):
    task = tmp_path / "cap_bound1.prim"
    task.write_text(TASK.read_text(encoding="utf-8").replace("at most 16", "at most 1"), encoding="utf-8")
    code = main(["run", str(task), "--hand", UTAH, "--out", str(tmp_path / "out"), "--no-progress", "-q"])
    assert code == 1
    html = (tmp_path / "out" / "report.html").read_text(encoding="utf-8")
    assert "0/1 succeeded" in html and "loop_bound_exceeded" in html and 'id="trace"' in html
