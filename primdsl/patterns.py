"""Force-pattern detectors for the Search primitive (pure Python + numpy, backend-independent).

`detect_gaps` finds the gaps between stacked layers from one stroke along a face (Nagata &
Yamanobe, A.7): the finger strokes up the back side of the towel stack in impedance
control with a small stiffness along the pushing axis, the contact force along that axis
shows a concavo-convex pattern, and "the last concave of the contact-force pattern is the
gap between the top and lower towels".

Method: the samples are binned on a uniform grid
of stroke position (`resolution`), smoothed by a moving average over `smooth` of travel,
and the local minima of the smoothed force whose prominence is at least `prominence` are
the *dips* (prominence as for peaks of the negated signal: the lower of the two highest
points between the dip and the nearest lower point, or the end, on either side, minus the
dip). Dips closer than `merge` keep the most prominent. A dip is a *gap* only when the
force climbs back from it by at least `min_rise` to the next crest (the highest point
before the next dip or the end): a real gap is followed by the next layer's full fold,
which pushes the finger back, while the top towel's free fold yields (it lifts as the
finger strokes it and drops back) and leaves a shallow dip with a small climb (measured
in simulation: true gaps climb 0.60-0.84 N, the top fold's dip 0.13-0.28 N, at the
defaults of the stroke below). The gap position is where the force has climbed `climb`
(a fraction) of the way from the dip to that crest. The finger leaves the surface on the
receding half of each fold, so the minimum lies before the cusp and the climb back starts
at the cusp: the half-way point is an unbiased estimate, unlike the minimum or the crests.

All tuning parameters are keyword arguments; their defaults are the values that found the
top gap within 2 mm on the simulated stacks (K 20 N/m, D 50 N s/m, 0.5 N reference,
10 mm/s): they become parameters of the Search primitive in task files.
"""
from __future__ import annotations

from dataclasses import field
from typing import Sequence

import numpy as np

from .records import record

__all__ = ["GapResult", "detect_gaps"]


@record(kw_only=False)
class GapResult:
    """What `detect_gaps` found, positions in the units of the input (stroke order).

    `gaps` are the gap positions, lowest first; `top_gap` is the last one (None if none).
    `dips`/`crests`/`prominences` describe the accepted dips, one entry per gap.
    """

    gaps: tuple[float, ...]
    dips: tuple[float, ...]
    crests: tuple[float, ...]
    prominences: tuple[float, ...]
    grid: np.ndarray = field(repr=False, compare=False, default_factory=lambda: np.zeros(0))
    smoothed: np.ndarray = field(repr=False, compare=False, default_factory=lambda: np.zeros(0))

    @property
    def top_gap(self) -> float | None:
        return self.gaps[-1] if self.gaps else None


def _bin(position: np.ndarray, force: np.ndarray, resolution: float) -> tuple[np.ndarray, np.ndarray]:
    lo = float(position.min())
    idx = np.floor((position - lo) / resolution + 0.5).astype(int)
    n = int(idx.max()) + 1
    counts = np.bincount(idx, minlength=n)
    sums = np.bincount(idx, weights=force, minlength=n)
    grid = lo + resolution * np.arange(n)
    have = counts > 0
    values = np.interp(grid, grid[have], sums[have] / counts[have])
    return grid, values


def _smooth(values: np.ndarray, window: int) -> np.ndarray:
    if window <= 1:
        return values.copy()
    kernel = np.ones(window)
    num = np.convolve(values, kernel, mode="same")
    den = np.convolve(np.ones_like(values), kernel, mode="same")
    return num / den


def _dip_prominences(s: np.ndarray, minima: np.ndarray) -> np.ndarray:
    out = np.empty(len(minima))
    n = len(s)
    for k, i in enumerate(minima):
        v = s[i]
        j = i - 1
        left = v
        while j >= 0 and s[j] >= v:
            left = max(left, s[j])
            j -= 1
        j = i + 1
        right = v
        while j < n and s[j] >= v:
            right = max(right, s[j])
            j += 1
        out[k] = min(left, right) - v
    return out


def detect_gaps(position: Sequence[float], force: Sequence[float], *, smooth: float = 0.0008,
                prominence: float = 0.12, min_rise: float = 0.35, merge: float = 0.005,
                climb: float = 0.3, resolution: float = 0.0001) -> GapResult:
    """Gaps along a stroke from samples of stroke position (m) and pushing force (N).

    smooth: moving-average width, in position units (default 0.8 mm).
    prominence: least prominence of a dip (0.12 N).
    min_rise: least climb from a dip to the next crest for the dip to be a gap (0.35 N).
    merge: dips closer than this keep only the most prominent (5 mm).
    climb: fraction of the dip-to-crest climb where the gap is placed (0.3).
    resolution: bin width of the position grid (0.1 mm).
    Samples need not be ordered; samples at the same position are averaged.
    """
    p = np.asarray(position, dtype=float).ravel()
    f = np.asarray(force, dtype=float).ravel()
    if p.shape != f.shape:
        raise ValueError(f"position and force differ in length: {p.size} and {f.size}")
    ok = np.isfinite(p) & np.isfinite(f)
    p, f = p[ok], f[ok]
    if p.size < 3 or float(p.max() - p.min()) < 2 * resolution:
        return GapResult((), (), (), ())
    grid, values = _bin(p, f, resolution)
    s = _smooth(values, max(1, int(round(smooth / resolution))))
    inner = np.arange(1, len(s) - 1)
    minima = inner[(s[inner] < s[inner - 1]) & (s[inner] <= s[inner + 1])]
    prom = _dip_prominences(s, minima)
    keep = minima[prom >= prominence]
    kprom = prom[prom >= prominence]
    chosen: list[int] = []
    for k in np.argsort(-kprom, kind="stable"):
        i = int(keep[k])
        if all(abs(grid[i] - grid[j]) >= merge for j in chosen):
            chosen.append(i)
    chosen.sort()
    gaps, dips, crests, proms = [], [], [], []
    for n, i in enumerate(chosen):
        end = chosen[n + 1] if n + 1 < len(chosen) else len(s)
        c = i + int(np.argmax(s[i:end]))
        rise = s[c] - s[i]
        if rise < min_rise:
            continue
        level = s[i] + climb * rise
        j = i + int(np.argmax(s[i:c + 1] >= level))
        if j > i:  # interpolate between grid points j-1 and j
            a = (level - s[j - 1]) / (s[j] - s[j - 1])
            pos = grid[j - 1] + a * (grid[j] - grid[j - 1])
        else:
            pos = grid[j]
        gaps.append(float(pos))
        dips.append(float(grid[i]))
        crests.append(float(grid[c]))
        proms.append(float(min(rise, prom[np.searchsorted(minima, i)])))
    return GapResult(tuple(gaps), tuple(dips), tuple(crests), tuple(proms), grid, s)
