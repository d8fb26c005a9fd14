"""The final nutation of a spin-up and of a passage through gamma = 1, measured over a coast
window sized from the end modes' frequencies: stable under a halved step and a doubled
window to its stated tolerance."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from dualspin import load_case
from dualspin.analysis import maneuver as mv
from dualspin.analysis import slowflow as sf
from dualspin.errors import ParameterError

PAPER = Path(__file__).parents[2] / "config" / "cases" / "paper_eq63.yaml"
THETA = math.radians(0.3)


@pytest.fixture(scope="module")
def paper():
    return load_case(PAPER)


def test_window_spans_whole_periods_of_the_slowest_frequency(paper):
    p, spin = mv._steady(sf.mode_state(paper, THETA))
    end = sf.SteadySpin(spin.H, spin.h_a + 2000.0)
    w = mv.coast_window(p, end)
    w1, w2 = w.modes
    assert w.slow == pytest.approx(min(2 * w1, w2 - w1)) and w.fast == pytest.approx(2 * w2)
    assert w.duration == pytest.approx(mv.COAST_BEATS * 2 * math.pi / w.slow, rel=1e-12)
    assert w.dt * w.samples == pytest.approx(w.duration, rel=1e-12)
    assert w.dt <= 2 * math.pi / (mv.SAMPLES_PER_PERIOD * w.fast)
    twice = mv.coast_window(p, end, beats=2 * mv.COAST_BEATS)
    assert twice.duration == pytest.approx(2 * w.duration, rel=1e-12)
    for key, kw in (("beats", {"beats": 0}), ("samples_per_period", {"samples_per_period": 4})):
        with pytest.raises(ParameterError, match=f"^{key}: "):
            mv.coast_window(p, end, **kw)


def _stable(study):
    base = study(mv.COAST_BEATS, mv.SAMPLES_PER_PERIOD)
    longer = study(2 * mv.COAST_BEATS, mv.SAMPLES_PER_PERIOD)
    finer = study(mv.COAST_BEATS, 2 * mv.SAMPLES_PER_PERIOD)
    for b, lo, fi in zip(base, longer, finer, strict=True):
        for other in (lo, fi):
            assert abs(other["theta_full"] / b["theta_full"] - 1.0) < b["theta_rtol"], (
                b["torque"], b["theta_full"], other["theta_full"])
    return base


@pytest.mark.slow  # compiles the batch integrator (numba)
def test_spin_up_final_nutation_stable_under_halved_step_and_doubled_window(paper):
    """The smallest torque's coast was 8 samples on a 1.26 s grid: 0.3007 deg, against
    0.30033 deg densely sampled; every torque now agrees to 1e-5."""
    rows = _stable(lambda b, s: mv.spin_up(paper, [2.0, 20.0], 2000.0, THETA, 401, b, s)[1])
    theta = [math.degrees(r["theta_full"]) for r in rows]
    assert theta == pytest.approx([0.300329, 0.300328], abs=2e-6)
    for r in rows:  # the rigid counterpart starts where the flexible craft starts
        start = r["rigid_start"]
        assert start["theta_flexible"] == pytest.approx(start["theta"], rel=1e-3)
        assert r["window"]["duration"] == pytest.approx(rows[0]["window"]["duration"])


@pytest.mark.slow  # compiles the batch integrator (numba)
def test_passage_final_nutation_stable_under_halved_step_and_doubled_window(paper):
    """The end modes beat with a 6.9 s period: a 10 s window moved the reported nutation
    by +-10 % with its phase; whole beats move it by less than 1e-5."""
    rows = _stable(lambda b, s: mv.resonance_passage(paper, (1.3, 0.8), [20.0, 2000.0], THETA,
                                                     501, b, s)[1])
    w = rows[0]["window"]
    assert 2 * math.pi / w["slow"] == pytest.approx(6.93, abs=0.01)
    assert [math.degrees(r["theta_full"]) for r in rows] == pytest.approx([0.1665, 0.2130],
                                                                          abs=1e-4)
    assert np.isfinite([r["nutation_share"] for r in rows]).all()
