"""Integrator validation verdicts and the comparison tables."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dualspin import load_case
from dualspin.analysis.validation import (
    comparison_table,
    fit_metrics,
    integrator_convergence,
    measured_frequencies,
    require,
    verdict,
)
from dualspin.errors import ValidationFailed
from dualspin.model.integrate import Integrator

PAPER = Path(__file__).resolve().parents[1] / "config/cases/paper_eq63.yaml"


@pytest.fixture(scope="module")
def paper():
    return load_case(PAPER)


def test_convergence_passes_and_fails_as_bounds_say(paper):
    table = integrator_convergence(paper, ["DOP853", "LSODA"], [1e-4, 1e-6, 1e-8], 5.0, 0.05)
    # the difference from the reference shrinks with rtol, for every method
    for _, g in table.groupby("method"):
        g = g.sort_values("rtol")
        assert np.all(np.diff(g.max_rel_diff.to_numpy()) > 0)
    assert verdict(table, 1000.0, 1e-7)["ok"]
    bad = verdict(table, 1000.0, 1e-14)
    assert not bad["ok"] and any("drifts by" in f for f in bad["failures"])
    with pytest.raises(ValidationFailed):
        require(bad)
    strict = verdict(table, 1.0, 1.0)  # agreement to 1 x rtol is not what DOP853 delivers
    assert not strict["ok"] and any("differs from the reference" in f for f in strict["failures"])


def test_measured_frequencies_recover_a_known_signal():
    tau = np.linspace(0, 400, 4001)
    n1, n2 = 1.0262, 0.29652
    wx = 0.5 * np.cos(n1 * tau + 0.3) + 0.1 * np.cos(n2 * tau)
    wy = 0.5 * np.sin(n1 * tau + 0.3) + 0.03 * np.sin(n2 * tau)
    got = measured_frequencies(tau, wx, wy, (1.0, 0.3))
    assert got == pytest.approx((n1, n2), abs=1e-8)


def test_comparison_table_paper_case(paper):
    pc = comparison_table(paper, 40.0, 0.5, Integrator("DOP853", 1e-11, 1e-13))
    # every solution starts on the initial state (the derived variant exactly)
    assert pc.wx_bar_derived.iloc[0] == pytest.approx(pc.wx_bar_numerical.iloc[0], abs=1e-12)
    assert pc.alpha_bar_improved.iloc[0] == pytest.approx(0.1, abs=1e-12)
    fit = fit_metrics(pc).set_index(["variable", "solution"])
    # first order in eps: the KBM error is a few eps^2-ish, the unperturbed error O(eps) * tau
    assert fit.loc[("wx_bar", "derived"), "max_abs_err"] < 0.05
    assert fit.loc[("wx_bar", "improved"), "max_abs_err"] < 1e-3
    assert fit.loc[("wx_bar", "unperturbed"), "max_abs_err"] > 0.3
    # the closed-form nutation angle follows the numerical one
    dn = np.max(np.abs(pc.nutation_deg_derived - pc.nutation_deg_numerical))
    assert dn < 0.1 * np.ptp(pc.nutation_deg_numerical)
