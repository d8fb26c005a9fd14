"""Integrator validation verdicts and the comparison tables."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from dualspin import load_case
from dualspin.analysis.validation import (
    comparison_table,
    fit_metrics,
    integrator_convergence,
    measured_frequencies,
    reference_integrator,
    reference_trajectory,
    require,
    verdict,
)
from dualspin.errors import ValidationFailed
from dualspin.model.integrate import Integrator

PAPER = Path(__file__).resolve().parents[2] / "config/cases/paper_eq63.yaml"


@pytest.fixture(scope="module")
def paper():
    return load_case(PAPER)


USED = Integrator("DOP853", 1e-11, 1e-13)


@pytest.fixture(scope="module")
def convergence(paper):
    return integrator_convergence(paper, ["DOP853", "LSODA"], [1e-4, 1e-6, 1e-8], 5.0, 0.05, USED)


@pytest.mark.slow  # compiles the batch integrator (numba)
def test_gate_and_study_with_one_reference_give_the_whole_table(paper, convergence):
    """The pipeline's gate (used rows) and study (study rows) share the gate's reference: the
    rows equal those of one call (run times aside), and the verdicts read them alike."""
    methods, rtols = ["DOP853", "LSODA"], [1e-4, 1e-6, 1e-8]
    ref = reference_trajectory(paper, 5.0, 0.05, reference_integrator(methods, rtols, USED))
    parts = [integrator_convergence(paper, methods, rtols, 5.0, 0.05, USED, roles=(role,),
                                    reference=ref) for role in ("study", "used")]
    assert list(parts[0].role.unique()) == ["study"] and list(parts[1].role.unique()) == ["used"]
    whole = pd.concat(parts, ignore_index=True).drop(columns="seconds")
    pd.testing.assert_frame_equal(whole, convergence.drop(columns="seconds"))
    assert reference_integrator(methods, rtols, USED) == Integrator("DOP853", 1e-13, 1e-15)
    assert verdict(parts[1], 1.0, 1e-7, 1e-8)["ok"]


@pytest.mark.slow  # compiles the batch integrator (numba)
def test_convergence_covers_the_used_settings_and_the_batch_path(convergence):
    used = convergence[convergence.role == "used"]
    assert set(used.path) == {"solve_ivp", "batch"}
    assert (used.rtol == USED.rtol).all() and (used.atol == USED.atol).all()
    # the batch path takes scipy's steps: agreement to round-off
    fast = used[used.path == "batch"].iloc[0]
    assert 0 < fast.diff_solve_ivp < 1e-11
    study = convergence[convergence.role == "study"]
    for _, g in study.groupby("method"):  # the error shrinks with rtol, for every method
        g = g.sort_values("rtol")
        assert np.all(np.diff(g.max_rel_diff.to_numpy()) > 0)
    # the global error stays below steps x rtol (the bound of verdict), with margin
    ratio = convergence.max_rel_diff / (convergence.steps * convergence.rtol)
    assert (ratio < 0.5).all() and (ratio > 1e-4).all()


@pytest.mark.slow  # compiles the batch integrator (numba)
def test_verdict_passes_and_fails_as_bounds_say(convergence):
    assert verdict(convergence, 1.0, 1e-7, 1e-8)["ok"]
    bad = verdict(convergence, 1.0, 1e-14, 1e-8)
    assert not bad["ok"] and any("drifts by" in f for f in bad["failures"])
    with pytest.raises(ValidationFailed):
        require(bad)
    strict = verdict(convergence, 1e-4, 1.0, 1.0)  # errors are not 1e-4 x steps x rtol
    assert not strict["ok"]
    assert any("differs from the reference" in f for f in strict["failures"])


@pytest.mark.slow  # compiles the batch integrator (numba)
def test_verdict_fails_when_the_batch_path_departs_from_solve_ivp(convergence):
    other = convergence.copy()
    other.loc[other.path == "batch", "steps_tried"] += 1  # one step more than solve_ivp
    bad = verdict(other, 1.0, 1e-7, 1e-8)
    assert not bad["ok"] and any("tries" in f for f in bad["failures"])
    other = convergence.copy()
    other.loc[other.path == "batch", "diff_solve_ivp"] = 1e-3
    bad = verdict(other, 1.0, 1e-7, 1e-8)
    assert not bad["ok"] and any("differs from solve_ivp" in f for f in bad["failures"])


@pytest.mark.slow  # compiles the batch integrator (numba)
def test_verdict_fails_on_loose_used_settings(paper):
    """rtol 1e-4 in config.integrator: within its own error bound, not accurate enough."""
    table = integrator_convergence(
        paper, ["DOP853"], [1e-8], 5.0, 0.05, Integrator("DOP853", 1e-4, 1e-6)
    )
    bad = verdict(table, 1.0, 1e-7, 1e-8)
    assert not bad["ok"] and all("used" in f for f in bad["failures"])
    assert any("rtol=0.0001" in f and "> truth_accuracy" in f for f in bad["failures"])
    assert verdict(table, 1.0, 1e-7, 1e-2)["ok"]  # a looser requirement lets it pass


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


def test_random_cases_stop_when_too_few_draws_are_valid(paper):
    from dualspin.analysis.sweep import random_cases
    from dualspin.errors import ParameterError

    assert len(random_cases(paper, 3)) == 3
    with pytest.raises(ParameterError, match="valid spacecraft"):
        random_cases(paper, 3, mass=1e6, max_draws=50)  # every tip outweighs the platform


def test_frequency_fit_that_does_not_converge_raises(monkeypatch):
    from scipy.optimize import OptimizeResult

    from dualspin.analysis import validation
    from dualspin.errors import DualspinError

    def stalled(fun, x0, **kw):
        return OptimizeResult(x=x0, success=False, nit=4000, message="Maximum iterations")

    monkeypatch.setattr(validation, "minimize", stalled)
    tau = np.linspace(0, 40, 81)
    with pytest.raises(DualspinError, match="did not converge"):
        measured_frequencies(tau, np.cos(tau), np.sin(tau), (1.0, 0.3))
