"""Peaks over the phase torus, the amplitude bound, the measurement window, the full peak."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from dualspin import kbm
from dualspin.analysis import envelope as E
from dualspin.analysis.pointing import add_pointing_columns
from dualspin.analysis.sweep import ShapeGrid, peak_nutation
from dualspin.model import batch
from dualspin.model.integrate import Integrator, simulate_tau
from dualspin.model.parameters import load_case
from dualspin.model.scaling import barred, barred_initial

CASES = Path(__file__).resolve().parents[2] / "config" / "cases"


@pytest.fixture(scope="module")
def case():
    return load_case(CASES / "paper_eq63.yaml")


def spread(case, n=7):
    """The case's barred parameters with gamma spread over (0.2, 2.5) and the initial
    state scaled: shape (n,), some incommensurate rates, some near-commensurate."""
    bar = barred(case)
    p = {k: getattr(bar, k) for k in kbm.PARAMETER_KEYS}
    p["gamma"] = np.array([0.2, 0.297, 0.45, 0.6, 0.75, 1.6, 2.5])[:n]
    ini = {k: v * np.linspace(0.5, 1.5, n) for k, v in vars(barred_initial(case)).items()}
    return kbm.solve(p, ini, "derived")


def test_nutation_on_the_torus_is_that_of_the_states(case):
    """sampled_peak (barred H of the module docstring) = sweep.peak_nutation (SI H)."""
    tau = np.arange(0.0, 100.0, 0.25)
    g = ShapeGrid(*(np.array([v]) for v in (0.0, 0.0, case.Ix, case.Iy, case.Iz)),
                  np.array([True]))
    peak, _, _ = peak_nutation(case, g, "derived", tau)
    theta, _ = E.sampled_peak(kbm.solve_case(case, "derived"), tau)
    assert np.degrees(theta) == pytest.approx(peak[0], rel=1e-12)


def test_bound_above_torus_peak_above_any_sampled_max(case):
    sol = spread(case)
    peak, bound = E.torus_peak(sol), E.harmonic_bound(sol)
    w = E.measurement_window(sol)
    for i in range(sol.shape[0]):
        one = kbm.solve({k: v[i] for k, v in sol.parameters.items()},
                        {k: v[i] for k, v in _initial(case, sol.shape[0]).items()}, "derived")
        tau = np.arange(0.0, 10 * float(w.tau_end[i]), float(w.dtau[i]) / 2)
        t, d = E.sampled_peak(one, tau)
        assert t <= peak.theta[i] + peak.theta_resolution[i] + 1e-15
        assert d <= peak.delta[i] + peak.delta_resolution[i] + 1e-15
        # ten beats sampled finely come close to the peak over all time
        assert peak.theta[i] - t < 1e-3 * peak.theta[i]
    assert np.all(bound.theta >= peak.theta + peak.theta_resolution)
    assert np.all(bound.delta >= peak.delta + peak.delta_resolution)
    assert np.all(peak.delta <= peak.theta + peak.theta_resolution)  # |delta| <= theta


def _initial(case, n):
    return {k: v * np.linspace(0.5, 1.5, n) for k, v in vars(barred_initial(case)).items()}


def test_resolution_bounds_the_error_of_a_coarser_grid(case):
    sol = spread(case)
    fine = E.torus_peak(sol)
    assert np.all(fine.theta_resolution < 1e-6 * fine.theta)
    coarse = E.torus_peak(sol, n_xi=8, n_psi=16)
    for v, r in (("theta", "theta_resolution"), ("delta", "delta_resolution")):
        lo, res = getattr(coarse, v), getattr(coarse, r)
        truth = getattr(fine, v)
        assert np.all(res >= 0) and np.all(lo <= truth + getattr(fine, r))
        assert np.all(truth <= lo + res + 1e-15)


def test_chunked_and_masked(case, monkeypatch):
    sol = spread(case)
    whole = E.torus_peak(sol)
    monkeypatch.setattr(E, "CHUNK_SAMPLES", 1000)  # one point per chunk
    parts = E.torus_peak(sol)
    np.testing.assert_array_equal(whole.theta, parts.theta)
    np.testing.assert_array_equal(E.harmonic_bound(sol).theta,
                                  E.harmonic_bound(sol).theta)
    bar = {k: np.array([v, v]) for k, v in barred(case).as_dict().items()
           if k in kbm.PARAMETER_KEYS}
    bar["gamma"] = np.array([1.0, bar["gamma"][0]])
    two = kbm.solve(bar, barred_initial(case), "derived")
    p = E.torus_peak(two)
    assert np.isnan(p.theta[0]) and np.isfinite(p.theta[1])
    assert np.isnan(E.harmonic_bound(two).theta[0])
    assert np.isnan(E.measurement_window(two).tau_end[0])


def test_window_spans_whole_beats_at_the_stated_step(case):
    sol = kbm.solve_case(case, "derived")
    w = E.measurement_window(sol)
    nu_p, nu_t = (float(sol.constants[k]) for k in ("nu_precession", "nu_torsion"))
    # the paper's craft: gamma ~ 0.3, the slowest beat is xi - 3 psi
    assert float(w.slowest_beat) == pytest.approx(abs(nu_p - 3 * nu_t), rel=1e-14)
    assert float(w.tau_end) * float(w.slowest_beat) == pytest.approx(2 * 2 * np.pi)
    assert float(w.dtau) * float(w.fastest) * 32 == pytest.approx(2 * np.pi)
    # the fastest: xi + 2 psi against its mirror, the 2 (xi + 2 psi) of |H|^2
    assert float(w.fastest) == pytest.approx(2 * nu_p + 4 * nu_t, rel=1e-14)
    w3 = E.measurement_window(sol, beats=3, samples_per_period=64)
    assert float(w3.tau_end) == pytest.approx(1.5 * float(w.tau_end))
    assert float(w3.dtau) == pytest.approx(0.5 * float(w.dtau))


def test_full_peak_is_the_simulated_max_and_near_the_torus_peak(case):
    sol = kbm.solve_case(case, "improved")
    w = E.measurement_window(sol)
    tau = np.arange(0.0, float(w.tau_end), float(w.dtau))
    full = E.full_peak(batch.params_from_cases([case]), batch.y0_from_cases([case]), tau)
    assert full.status.tolist() == [0]
    df = add_pointing_columns(simulate_tau(case, tau[-1], float(w.dtau), Integrator(
        "DOP853", 1e-10, 1e-12), attitude=True), case)
    assert np.degrees(full.theta[0]) == pytest.approx(df.nutation_deg.max(), rel=1e-7)
    assert np.degrees(full.delta[0]) == pytest.approx(df.pointing_deg.abs().max(), rel=1e-7)
    peak = E.torus_peak(sol)
    # the closed form's error is O(eps^2) of the amplitude: 2.5e-4 of theta here
    assert abs(full.theta[0] - peak.theta) < 1e-3 * peak.theta
    # doubling the window and halving the step moves the measured envelope by less than
    # what the window misses of the peak over all time (closed form) and the sampling bound
    tau2 = np.arange(0.0, 2 * float(w.tau_end), float(w.dtau) / 2)
    full2 = E.full_peak(batch.params_from_cases([case]), batch.y0_from_cases([case]), tau2)
    miss, _ = E.window_deficit(sol, tau, peak=peak)
    assert 0 < miss < 1e-3 * peak.theta
    moved = full2.theta[0] - full.theta[0]
    assert 0 <= moved <= miss + E.sampling_resolution(peak, w.dtau)
    # the closed form's own sampled max never exceeds its peak over all time
    assert np.all(E.window_deficit(sol, tau2, peak=peak)[0] >= -peak.theta_resolution)


def test_bad_inputs(case):
    sol = kbm.solve_case(case, "derived")
    with pytest.raises(Exception, match="boresight"):
        E.torus_peak(sol, boresight=(0, 0, 0))
    with pytest.raises(Exception, match="n_psi"):
        E.torus_peak(sol, n_psi=4)
    with pytest.raises(Exception, match="beats"):
        E.measurement_window(sol, beats=0)
    with pytest.raises(Exception, match="y0"):
        E.full_peak(batch.params_from_cases([case]), np.zeros((2, 6)), [0.0, 1.0])
    assert dataclasses.is_dataclass(E.torus_peak(sol))
