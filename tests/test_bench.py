"""bench/run.py end to end at its smallest size: every measurement runs and the report
names every key it promises (the numbers themselves belong to bench/results.md)."""
from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.sim


def _bench_run():
    spec = importlib.util.spec_from_file_location("bench_run", ROOT / "bench" / "run.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["bench_run"] = mod
    spec.loader.exec_module(mod)  # type: ignore[union-attr]
    return mod


def test_the_benchmark_suite_runs_and_reports_every_ratio(tmp_path):
    run = _bench_run()
    m = run.measure(quick=True, trials=None, towel_trials=None, progress=False, size="smoke")
    for key in ("check_latency_ratio", "frontend_ratio", "sim_overhead_ratio_cap", "jobs_speedup"):
        assert isinstance(m[key], float) and m[key] > 0, key
    assert m["frontend_ratio"] > 1  # the front end does more than the bare parse it contains
    assert m["details"]["jobs"]["same_outcomes"]
    cap = m["success"]["childproof_cap"]["utah_mit"]
    assert set(cap) == {"none", "default"}
    for cell in cap.values():
        assert cell["trials"] == 2 and 0 <= cell["successes"] <= 2 and cell["unclassified"] == 0
        assert cell["ci95"][0] <= cell["rate"] <= cell["ci95"][1]
    text = run.markdown(m)
    assert "| `jobs_speedup` |" in text and "| childproof_cap | utah_mit | default |" in text
    oc = m["details"]["sim_overhead_cap"]  # both parts per tick, the pairs' spread, the CPU-time ratio
    assert oc["pair_ratio_spread"]["min"] <= oc["pair_ratio_spread"]["median"] <= oc["pair_ratio_spread"]["max"]
    assert oc["cpu_mj_step_us_per_tick"] > 0 and "interleaved pairs' ratios" in text and "in CPU time" in text
    json.dumps(m)


def test_a_full_report_keeps_the_sections_other_scripts_wrote():
    """bench/run.py rewrites bench/results.md; bench/articulated.py's and bench/scenes.py's
    sections come through unchanged, and nothing else of the old file does."""
    run = _bench_run()
    old = ("# old ratios\n\n<!-- articulated -->\nA table\n<!-- /articulated -->\n\nstale\n"
           "<!-- scenes -->\nS table\n<!-- /scenes -->\n")
    new = run.keep_sections("# Benchmark results\n\nnew ratios\n", old)
    assert new == ("# Benchmark results\n\nnew ratios\n\n<!-- articulated -->\nA table\n<!-- /articulated -->\n\n"
                   "<!-- scenes -->\nS table\n<!-- /scenes -->\n")
    assert run.keep_sections("x\n", "no sections\n") == "x\n"
