"""The fused screening bound equals the amplitude bound of the sampled solution's spectrum,
bounds the torus peak from above, and flags what the closed form masks."""

import numpy as np
import pytest

from dualspin import kbm, load_case
from dualspin.analysis import envelope
from dualspin.kbm.screen import screen
from dualspin.model.scaling import barred, barred_initial

CASE = load_case("config/cases/paper_eq63.yaml")


def _points(n=400, seed=0):
    rng = np.random.default_rng(seed)
    bar = dict(barred(CASE).__dict__)
    for k in ("Ix", "Iy", "Iz", "gamma"):
        bar[k] = np.asarray(bar[k]) * (1 + 0.4 * rng.uniform(-1, 1, n))
    bar["gamma"][:3] = (1.0, 1.0 / 3.0, 0.99999)  # resonant and near-resonant points
    return bar, barred_initial(CASE)


@pytest.mark.parametrize("variant", kbm.VARIANTS)
def test_screen_equals_the_spectral_amplitude_bound(variant):
    bar, ini = _points()
    values, flags = screen(bar, ini, variant)
    sol = kbm.solve(bar, ini, variant)
    assert np.array_equal(flags, np.asarray(sol.flags))
    ref = envelope.harmonic_bound(sol).theta
    assert np.array_equal(np.isnan(ref), np.isnan(values["theta_bound"]))
    assert np.nanmax(np.abs(values["theta_bound"] - ref) / ref) < 1e-12
    assert np.nanmax(np.abs(values["rms_wx"] - sol.rms()["rms_wx"])) < 1e-12
    # one point as scalars runs the same compiled loop (one signature): the same bits
    for j in (1, 150):
        one, f1 = screen({k: v[j] if np.ndim(v) else v for k, v in bar.items()}, ini, variant)
        assert f1 == flags[j]
        assert np.array_equal(one["theta_bound"], values["theta_bound"][j], equal_nan=True)
        assert np.array_equal(one["rms_wx"], values["rms_wx"][j], equal_nan=True)


def test_screen_bounds_the_torus_peak_and_the_pointing_error():
    bar, ini = _points(200, seed=1)
    values, _ = screen(bar, ini, "improved")
    peak = envelope.torus_peak(kbm.solve(bar, ini, "improved"))
    ok = np.isfinite(peak.theta)
    assert ok.sum() > 150
    assert np.all(values["theta_bound"][ok] >= peak.theta[ok])
    assert np.all(values["theta_bound"][ok] >= peak.delta[ok])
    assert np.median(values["theta_bound"][ok] / peak.theta[ok]) < 1.1  # a tight bound
