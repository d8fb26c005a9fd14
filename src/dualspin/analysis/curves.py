"""Features of a sampled curve y(x): local minima and level crossings, one rule each.

Used by the sweeps (Fig 4's minima), the figures (minima marked, resonance lines drawn) and
the report's claims, so that a minimum or a crossing means the same thing everywhere.
"""

from __future__ import annotations

import numpy as np


def local_minima(y: np.ndarray) -> list[int]:
    """Indices i of the interior local minima of ``y``: y[i-1] > y[i] <= y[i+1], all finite.

    A flat bottom counts once, at its first sample; NaN neighbours exclude a sample.
    """
    y = np.asarray(y, dtype=float)
    return [
        i
        for i in range(1, len(y) - 1)
        if np.isfinite(y[i - 1 : i + 2]).all() and y[i - 1] > y[i] <= y[i + 1]
    ]


def refine_minimum(x: np.ndarray, y: np.ndarray, i: int) -> tuple[float, float]:
    """(x, y) of the vertex of the parabola through samples i-1, i, i+1 (uniform x).

    On a flat or concave triple the sample itself is returned. The vertex lies within half a
    spacing of x[i], so the location is known to the grid spacing at worst.
    """
    y0, y1, y2 = (float(v) for v in y[i - 1 : i + 2])
    h = float(x[i + 1] - x[i])
    denom = y0 - 2 * y1 + y2
    if not denom > 0:
        return float(x[i]), y1
    shift = h * (y0 - y2) / (2 * denom)
    return float(x[i] + shift), y1 - (y0 - y2) * shift / (4 * h)


def level_crossings(x: np.ndarray, y: np.ndarray, level: float) -> list[float]:
    """x where the sampled y reaches ``level``: samples equal to it, or a sign change of
    y - level between finite neighbours (linear interpolation), sorted."""
    x = np.asarray(x, dtype=float)
    d = np.asarray(y, dtype=float) - level
    out = [float(x[i]) for i in np.flatnonzero(d == 0)]
    ok = np.isfinite(d[:-1]) & np.isfinite(d[1:])
    for i in np.flatnonzero(ok & (d[:-1] * d[1:] < 0)):
        out.append(float(x[i] - d[i] * (x[i + 1] - x[i]) / (d[i + 1] - d[i])))
    return sorted(out)


def bracketing_samples(x: np.ndarray, crossing: float) -> tuple[int, int]:
    """Indices of the samples of sorted ``x`` on either side of ``crossing`` (equal if on one)."""
    x = np.asarray(x, dtype=float)
    j = int(np.searchsorted(x, crossing))
    if j < len(x) and x[j] == crossing:
        return j, j
    return max(j - 1, 0), min(j, len(x) - 1)


def ridge_at_resonance(k2, gamma, rms, valid) -> dict:
    """Where rms(k2) peaks and whether that is at a gamma = 1 crossing.

    The peak is at the resonance if no valid sample lies strictly between the largest valid
    rms sample and a crossing of gamma = 1 (so masked points around the singularity and the
    sample spacing are both allowed for).
    """
    order = np.argsort(k2)
    k2, gamma, rms, valid = (np.asarray(a)[order] for a in (k2, gamma, rms, valid))
    crossings = level_crossings(k2, gamma, 1.0)
    good = valid & np.isfinite(rms)
    if not good.any():
        return {"crossings": crossings, "peak": None, "at_crossing": False}
    j = int(np.flatnonzero(good)[np.argmax(rms[good])])
    peak = {"k2": float(k2[j]), "gamma": float(gamma[j]), "rms": float(rms[j])}
    at = False
    for x in crossings:
        lo, hi = sorted((k2[j], x))
        between = good & (k2 > lo) & (k2 < hi)
        at = at or not between.any()
    return {"crossings": crossings, "peak": peak, "at_crossing": at}
