"""The shape search's measures: flat objectives, and confirmations that can fail.

Synthetic stencils stand in for the full equations: each point's objective is the max over
the samples of a signal A(d) + c(d) b(tau) (a real minimum of A at the centre plus a beat or
a fast oscillation whose amplitude c peaks at the centre), so a window or a sampling
artefact can be placed exactly where today's single-window check cannot see it.
"""

from __future__ import annotations

import numpy as np
import pytest

from dualspin.analysis import design as D
from dualspin.verdict import Verdict

OFFSETS = np.linspace(-1.0, 1.0, D.STENCIL)  # stencil offsets (in units of BASIN)


def measure(signal, tau_end, dtau):
    """The stencil measured as the design measures it: max of each point's signal over
    samples 0, dtau, ... (window tau_end), in each of the checks of D.CHECKS."""
    tau, picks = D.check_grids(tau_end, dtau)
    series = np.array([signal(d, tau) for d in OFFSETS])
    return {c: series[:, sel].max(axis=1) for c, sel in picks.items()}


def old_check(signal, tau_end=200.0, dtau=0.5):
    """Today's check: the least sample of one measurement inside the stencil."""
    return D.verdict(measure(signal, tau_end, dtau)["base"])[0]


def A(d):
    return 0.2701 + 2e-6 * d**2  # the minimum the objective really has, at the centre


def window_artefact(d, tau):
    """A slow beat (period 500) whose maximum falls at tau = 262 for the centre (just after
    the old window's end at 200) and at tau = 53 for the others; the centre's is largest."""
    t_d = 262.0 if d == 0 else 53.0
    c = 2.3e-4 - 1e-5 * d**2
    return A(d) + c * 0.5 * (1 + np.cos(2 * np.pi * (tau - t_d) / 500.0))


def sampling_artefact(d, tau):
    """A fast oscillation (period 1) whose maxima fall between the samples 0.5 apart for
    the centre and on them for the others; the centre's amplitude is largest."""
    t_d = 0.25 if d == 0 else 0.0
    c = 1.6e-4 - 1e-5 * d**2
    return A(d) + c * 0.5 * (1 + np.cos(2 * np.pi * (tau - t_d)))


def no_artefact(d, tau):
    """The same beat and oscillation for every point: the minimum of A is real."""
    return A(d) + 1e-4 * 0.5 * (1 + np.cos(2 * np.pi * tau / 37.0))


def test_window_artefact_passes_the_old_check_and_is_refuted():
    assert old_check(window_artefact) == Verdict.CONFIRMED
    j = D.judge(measure(window_artefact, 200.0, 0.5))
    assert j["verdict"] == Verdict.REFUTED and "window artefact" in j["reason"]
    assert j["margins"]["base"] > 0 >= j["margins"]["doubled_window"]


def test_sampling_artefact_passes_the_old_check_and_is_refuted():
    assert old_check(sampling_artefact) == Verdict.CONFIRMED
    j = D.judge(measure(sampling_artefact, 200.0, 0.5))
    assert j["verdict"] == Verdict.REFUTED and "sampling artefact" in j["reason"]
    assert j["margins"]["base"] > 0 >= j["margins"]["halved_step"]


def test_a_real_minimum_is_confirmed_with_its_resolution():
    j = D.judge(measure(no_artefact, 200.0, 0.5))
    assert j["verdict"] == Verdict.CONFIRMED
    assert 0 <= j["resolution"] < min(j["margins"].values())


def test_each_verdict_flips_with_the_numbers():
    base = A(OFFSETS)
    same = {c: base for c in D.CHECKS}
    assert D.judge(same)["verdict"] == Verdict.CONFIRMED
    # the doubled window shifts every value by more than the minimum's margin: unresolved
    shifted = {**same, "doubled_window": base + 1e-5}
    j = D.judge(shifted)
    assert j["verdict"] == Verdict.INCONCLUSIVE and j["resolution"] == pytest.approx(1e-5)
    # ... by less than the margin: resolved
    assert D.judge({**same, "doubled_window": base + 1e-7})["verdict"] == Verdict.CONFIRMED
    # the border lower in the base measurement by more than the resolution: keeps falling
    falling = {c: base - 1e-5 * OFFSETS for c in D.CHECKS}
    j = D.judge(falling)
    assert j["verdict"] == Verdict.REFUTED and "keep falling" in j["reason"]
    # a missing sample
    hole = {**same, "halved_step": np.where(OFFSETS == 1.0, np.nan, base)}
    assert D.judge(hole)["verdict"] == Verdict.INCONCLUSIVE
    # a 5 x 5 stencil
    Z = np.add.outer(A(OFFSETS), A(OFFSETS))
    assert D.judge({c: Z for c in D.CHECKS})["verdict"] == Verdict.CONFIRMED
    Z2 = Z.copy()
    Z2[1:-1, 1:-1] += 1e-4
    assert D.judge({**{c: Z for c in D.CHECKS}, "halved_step": Z2})["verdict"] == Verdict.REFUTED


def test_check_grids_nest_the_three_measurements():
    tau, picks = D.check_grids(10.0, 0.5)
    assert tau[picks["base"]][-1] == pytest.approx(10.0)
    assert np.allclose(np.diff(tau[picks["base"]]), 0.5)
    assert tau[picks["doubled_window"]][-1] == pytest.approx(20.0)
    assert np.allclose(np.diff(tau[picks["halved_step"]]), 0.25)
    assert tau[picks["halved_step"]][-1] == pytest.approx(10.0)
    # a window that is not a whole number of steps is rounded up
    tau, picks = D.check_grids(10.1, 0.5)
    assert tau[picks["base"]][-1] == pytest.approx(10.5)


def test_flat_objective_is_not_minimised():
    v = 0.27019 + np.array([0.0, 2.4e-4, 1e-4, np.nan])
    f = D.flatness(v, np.full(4, 1.5e-4))
    assert f["flat"] and f["range"] == pytest.approx(2.4e-4)
    assert f["resolution"] == pytest.approx(3e-4)
    assert f["message"] == "inconclusive: objective flat to 0.00024 within its resolution 0.0003"
    g = D.flatness(v, np.full(4, 1e-4))
    assert not g["flat"] and g["message"] is None
    # only the resolutions at the two extremes count; a point without one is not compared
    e = np.array([1e-5, 1e-5, 1.0, 1.0])
    assert not D.flatness(v, e)["flat"]
    assert D.flatness(v, np.array([np.nan, 1.5e-4, 1.5e-4, 1.5e-4]))["range"] == pytest.approx(
        1.4e-4)


def test_check_window_takes_the_longest_window_and_finest_step():
    import pandas as pd

    cf = pd.DataFrame({"window_tau_end": [90.0, 95.0], "window_dtau": [0.06, 0.05]})
    w = D.check_window(cf, 200.0, 0.5)
    assert w["ok"] and w["tau_end"] == 95.0 and w["dtau"] == 0.05
    w = D.check_window(cf, 50.0, 0.01)
    assert not w["ok"] and w["tau_end"] == 50.0 and w["dtau"] == 0.01
    assert "longer than design.tau_end = 50" in w["reason"]
    cf.loc[0, "window_tau_end"] = np.nan
    assert not D.check_window(cf, 200.0, 0.5)["ok"]
