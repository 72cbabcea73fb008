"""`primdsl.patterns.detect_gaps` on recorded Search strokes and on synthetic patterns."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from primdsl.patterns import detect_gaps

_DIR = Path(__file__).parent / "fixtures"
#: strokes of the early scripted sequence (40 mm from below the top, 10 and 20 mm/s),
#: recorded by bench/dev/record_fixtures.py (removed with the scaffolding; see git history)
FIXTURES = sorted(p for p in _DIR.glob("stroke_*.json") if not p.name.startswith("stroke_task_"))
#: strokes of the compiled task (tasks/towel_picking.prim, state C), recorded by
#: bench/dev/towel_strokes.py --save: thin and thick towels on both hands
TASK_FIXTURES = sorted(_DIR.glob("stroke_task_*.json"))


def load(path: Path) -> tuple[np.ndarray, np.ndarray, dict]:
    doc = json.loads(path.read_text())
    return np.array(doc["z_um"]) * 1e-6, np.array(doc["fx_mN"]) * 1e-3, doc


def test_there_are_fixtures():
    assert len(FIXTURES) >= 4 and len(TASK_FIXTURES) >= 4


@pytest.mark.parametrize("path", FIXTURES, ids=[p.stem for p in FIXTURES])
def test_top_gap_of_recorded_strokes(path):
    """The last concave is the gap between the top and the lower towels: within 2 mm."""
    z, fx, doc = load(path)
    res = detect_gaps(z, fx)
    assert res.top_gap == pytest.approx(doc["true_top_gap_z"], abs=0.002)
    # every gap found is a true gap (the stroke starts 40 mm below the top: not all of them)
    true = np.array(doc["true_gaps_z"])
    assert all(np.min(np.abs(true - g)) < 0.002 for g in res.gaps)
    assert len(res.gaps) >= 2


@pytest.mark.parametrize("path", TASK_FIXTURES, ids=[p.stem for p in TASK_FIXTURES])
def test_top_gap_of_the_compiled_tasks_strokes(path):
    """With the Search parameters the task gave, the last concave is the top towel's gap
    within 1 mm, and every gap found is a true gap."""
    z, fx, doc = load(path)
    res = detect_gaps(z, fx, **doc["params"])
    assert res.top_gap == pytest.approx(doc["true_top_gap_z"], abs=0.001)
    true = np.array(doc["true_gaps_z"])
    assert all(np.min(np.abs(true - g)) < 0.0015 for g in res.gaps)
    # the top towel's own fold (above the gap) is no gap: nothing above the top gap
    assert max(res.gaps) == res.top_gap and res.top_gap < doc["top_z"]


def test_task_fixtures_cover_thin_and_thick_towels():
    docs = [load(p)[2] for p in TASK_FIXTURES]
    assert {d["hand"] for d in docs} == {"fig6_minimal", "yaskawa_4f"}
    pitch = [d["true_gaps_z"][-1] - d["true_gaps_z"][-2] for d in docs]
    assert min(pitch) < 0.011 and max(pitch) > 0.015


@pytest.mark.parametrize("path", FIXTURES[:1], ids=[p.stem for p in FIXTURES[:1]])
def test_parameters_matter(path):
    z, fx, doc = load(path)
    assert detect_gaps(z, fx, prominence=5.0).gaps == ()
    assert detect_gaps(z, fx, min_rise=5.0).gaps == ()
    # samples in any order give the same result
    order = np.random.default_rng(0).permutation(len(z))
    assert detect_gaps(z[order], fx[order]).gaps == pytest.approx(detect_gaps(z, fx).gaps)
    # peak-based placement (climb=1: at the crest) is biased by millimetres
    assert detect_gaps(z, fx, climb=1.0).top_gap - doc["true_top_gap_z"] > 0.002


def _synthetic(cusps, pitch=0.012, noise=0.0, seed=0):
    """A stroke over folds of pitch `pitch`: force jumps up after each cusp and decays."""
    z = np.arange(-0.05, 0.0, 0.00002)
    f = np.full_like(z, 0.05)
    for c in cusps:
        after = (z >= c) & (z < c + pitch)
        f[after] = 0.9 - 0.8 * (z[after] - c) / pitch
    f += np.random.default_rng(seed).normal(0.0, noise, z.shape)
    return z, f


def test_synthetic_sawtooth():
    cusps = [-0.046, -0.034, -0.022]
    z, f = _synthetic([-0.058] + cusps, noise=0.02)  # the stroke starts on a fold's flank
    res = detect_gaps(z, f)
    assert len(res.gaps) == 3
    assert np.allclose(res.gaps, cusps, atol=5e-4)
    assert res.top_gap == pytest.approx(-0.022, abs=5e-4)


def test_no_pattern_no_gap():
    z = np.linspace(-0.05, 0.0, 3000)
    assert detect_gaps(z, 0.5 + 0.0 * z).top_gap is None
    assert detect_gaps(z, np.linspace(0.0, 1.0, 3000)).top_gap is None
    assert detect_gaps([0.0, 0.0], [0.1, 0.2]).gaps == ()
    with pytest.raises(ValueError):
        detect_gaps([0.0, 1.0], [0.1])
