"""The report page of `primdsl run --out` in a real headless browser, at 1400 px.

    python bench/report_page.py [--task tasks/towel_picking.prim] [--hand fig6_minimal] [--trials 3]
                                [--faults default] [--stills] [--out bench/out/report_page] [--json FILE]
                                [--browser chromium]

Runs the trials with ``--out``, opens ``report.html`` in headless Chromium (a new profile,
no network, no GPU), takes a screenshot (``report.png`` beside the page, to look at) and
measures the layout with a small script run in the page: the page's width against the
window's (no horizontal scroll), every image loaded and inside the text column, the
failure table inside the window. Prints the measures and exits 1 when one fails. Needs a
Chromium (Debian: ``apt-get install chromium``).
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WIDTH = 1400
MEASURE = """
window.addEventListener("load", () => {
  const r = e => e.getBoundingClientRect();
  const body = r(document.body);
  const imgs = [...document.images].map(i => ({id: i.id || i.className, loaded: i.complete && i.naturalWidth > 0,
                                               left: r(i).left, right: r(i).right, width: r(i).width}));
  const t = document.getElementById("failures");
  const m = {page_width: document.documentElement.scrollWidth, window_width: window.innerWidth,
             page_height: document.documentElement.scrollHeight, body_left: body.left, body_right: body.right,
             images: imgs, failure_table: t ? {left: r(t).left, right: r(t).right, rows: t.rows.length} : null,
             summary: (document.getElementById("summary") || {}).textContent || ""};
  const p = document.createElement("pre"); p.id = "measures"; p.textContent = JSON.stringify(m);
  document.body.appendChild(p);
});
"""


def browser_args(profile: str) -> list[str]:
    return ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
            "--disable-component-update", "--disable-sync", f"--user-data-dir={profile}"]


def measure(page: Path, browser: str) -> tuple[dict, Path]:
    shot = page.with_name("report.png")
    with tempfile.TemporaryDirectory() as tmp:
        probe = Path(tmp) / "page.html"
        probe.write_text(page.read_text(encoding="utf-8").replace("</body>", f"<script>{MEASURE}</script></body>"),
                         encoding="utf-8")
        common = browser_args(str(Path(tmp) / "profile")) + [f"--window-size={WIDTH},1200"]
        subprocess.run([browser, *common, f"--screenshot={shot}", "--window-size=1400,2600", page.as_uri()],
                       capture_output=True, timeout=120)
        dom = subprocess.run([browser, *common, "--virtual-time-budget=5000", "--dump-dom", probe.as_uri()],
                             capture_output=True, text=True, timeout=120).stdout
    start = dom.index('<pre id="measures">') + len('<pre id="measures">')
    text = dom[start:dom.index("</pre>", start)]
    return json.loads(text.replace("&quot;", '"').replace("&amp;", "&").replace("&lt;", "<").replace("&gt;", ">")), shot


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default=str(ROOT / "tasks" / "towel_picking.prim"))
    ap.add_argument("--hand", default="fig6_minimal")
    ap.add_argument("--trials", type=int, default=3)
    ap.add_argument("--faults", default="default")
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "out" / "report_page")
    ap.add_argument("--json", type=Path, help="also write the measures and checks here")
    ap.add_argument("--stills", action="store_true", help="capture the first trial's stills (run --stills)")
    ap.add_argument("--browser", default=shutil.which("chromium") or shutil.which("chromium-browser") or "chromium")
    a = ap.parse_args(argv)
    subprocess.run([sys.executable, "-m", "primdsl", "run", a.task, "--hand", a.hand, "--trials", str(a.trials),
                    "--faults", a.faults, "--out", str(a.out), "--no-progress", "-q", *(["--stills"] if a.stills else [])],
                   cwd=ROOT, check=False)
    page = a.out / "report.html"
    m, shot = measure(page, a.browser)
    checks = {
        "no horizontal scroll": m["page_width"] <= m["window_width"],
        "every image loaded": all(i["loaded"] for i in m["images"]) and len(m["images"]) >= 2 + (2 if a.stills else 0),
        "images inside the text column": all(m["body_left"] - 1 <= i["left"] and i["right"] <= m["body_right"] + 1
                                             for i in m["images"]),
        "failure table inside the window": m["failure_table"] is None or m["failure_table"]["right"] <= m["window_width"],
        "summary with its Wilson interval": "Wilson interval" in m["summary"],
    }
    res = {"task": Path(a.task).name, "hand": a.hand, "trials": a.trials, "faults": a.faults, "stills": a.stills,
           "measures": m,
           "checks": checks}
    print(json.dumps({**res, "page": str(page), "screenshot": str(shot)}, indent=1))
    if a.json:
        a.json.write_text(json.dumps(res, indent=1) + "\n", encoding="utf-8")
    return 0 if all(checks.values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
