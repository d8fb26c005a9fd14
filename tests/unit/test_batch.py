"""The compiled batch integrator against scipy's DOP853 (the baseline a user would write)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from dualspin import Case, DualspinError, ParameterError, load_case
from dualspin.analysis import sweep
from dualspin.model import eom
from dualspin.model.batch import (
    MAX_STEPS,
    NON_FINITE,
    STEP_TOO_SMALL,
    SUCCESS,
    integrate_batch,
    params_from_cases,
    solve_batch,
    t_from_tau,
    y0_from_cases,
)
from dualspin.model.scaling import to_barred

pytestmark = pytest.mark.slow  # compiles the batch integrator (numba)

PAPER = Path(__file__).parents[2] / "config" / "cases" / "paper_eq63.yaml"
RTOL, ATOL = 1e-10, 1e-12
TAU = np.linspace(0.0, 200.0, 2001)


def random_cases(n: int) -> list[Case]:
    """Paper spacecraft (Eq 62) with random tip shapes and rates."""
    return sweep.random_cases(load_case(PAPER), n, seed=1993)


@pytest.fixture(scope="module")
def cases():
    return random_cases(5)


@pytest.fixture(scope="module")
def batch(cases):
    t = t_from_tau(cases, TAU)
    return t, solve_batch(params_from_cases(cases), y0_from_cases(cases), t, RTOL, ATOL)


def test_agrees_with_solve_ivp_dop853(cases, batch):
    """Same method, tableau (scipy.integrate.DOP853's public A, B, E3, E5, D, A_EXTRA) and
    controller: the same steps and the same numbers.

    Equal step sequences are checked through nfev (scipy counts them the same way). The
    values then differ only by round-off in the order of summation, ~ n_steps * eps
    ~ 1e-13 of the amplitude; 1e-9 leaves a margin of 10^4 and is still 100 times below the
    ~ n_steps * rtol ~ 1e-7 by which two *different* rtol = 1e-10 integrators may differ.
    """
    t, res = batch
    assert np.all(res.status == SUCCESS)
    for i, case in enumerate(cases):
        sol = solve_ivp(eom.rhs, (t[i, 0], t[i, -1]), eom.initial_state(case), method="DOP853",
                        t_eval=t[i], rtol=RTOL, atol=ATOL, args=(eom.Params.of(case),))
        assert sol.success
        assert res.nfev[i] == sol.nfev
        _, ref = to_barred(case, t[i], sol.y)
        _, got = to_barred(case, t[i], res.y[i])
        amplitude = np.max(np.abs(ref), axis=1, keepdims=True)
        assert np.max(np.abs(got - ref) / amplitude) < 1e-9


def test_invariants_conserved(cases, batch):
    """|H| and T + V (T~ = 0) stay constant to far below the worst case n_steps * rtol."""
    _, res = batch
    for i, case in enumerate(cases):
        p = eom.Params.of(case)
        h = np.linalg.norm(eom.angular_momentum(res.y[i], p), axis=0)
        e = eom.energy(res.y[i], p)
        assert np.max(np.abs(h / h[0] - 1.0)) < 1e-9
        assert np.max(np.abs(e / e[0] - 1.0)) < 1e-9


def test_shared_grid_equals_per_row_grid(cases):
    case = cases[0]
    t = t_from_tau([case], TAU[:201])
    p, y0 = params_from_cases([case, case]), y0_from_cases([case, case])
    shared = integrate_batch(p, y0, t[0])
    per_row = integrate_batch(p, y0, np.vstack([t, t]), threads=1)
    np.testing.assert_array_equal(shared, per_row)
    assert shared.shape == (2, 6, 201)
    np.testing.assert_array_equal(shared[:, :, 0], y0)  # the interpolant at x = 0 is y0


def test_failures_are_flagged_not_silent():
    case = load_case(PAPER)
    p, y0 = eom.Params.of(case), eom.initial_state(case)
    # A = Iy makes the omega_y equation singular: the right-hand side is infinite at once.
    singular = p._replace(Iy=p.A)
    args = np.array([p, singular]), np.array([y0, y0]), np.linspace(0.0, 1.0, 5)
    y, status = integrate_batch(*args, return_status=True)
    assert list(status) == [SUCCESS, NON_FINITE]
    assert np.all(np.isfinite(y[0])) and np.all(np.isnan(y[1]))
    with pytest.raises(DualspinError, match="1 of 2 trajectories failed: 1: non-finite"):
        integrate_batch(*args)
    # at t = 1e15 s the float spacing (0.125 s) exceeds the step the accuracy needs: scipy
    # stops with "Required step size is less than spacing between numbers" after 14 calls
    late = 1e15 + np.linspace(0.0, 100.0, 3)
    res = solve_batch([p], [y0], late)
    assert res.status[0] == STEP_TOO_SMALL and res.nfev[0] == 14
    sol = solve_ivp(eom.rhs, (late[0], late[-1]), y0, method="DOP853", t_eval=late, rtol=RTOL,
                    atol=ATOL, args=(p,))
    assert sol.status == -1 and sol.nfev == 14
    res = solve_batch([p], [y0], np.linspace(0.0, 10.0, 3), max_steps=5)
    assert res.status[0] == MAX_STEPS and res.n_steps[0] == 5


@pytest.mark.parametrize(
    ("kwargs", "key"),
    [
        ({"params": np.ones((2, 7))}, "params"),
        ({"y0": np.ones((2, 10))}, "y0"),
        ({"t_eval": np.array([0.0, 1.0, 1.0])}, "t_eval"),
        ({"t_eval": np.ones((3, 4))}, "t_eval"),
        ({"y0": np.full((2, 6), np.nan)}, "y0"),
        ({"rtol": 1e-17}, "rtol"),
        ({"max_steps": 0}, "max_steps"),
        ({"threads": 0}, "threads"),
    ],
)
def test_bad_input_is_a_parameter_error(kwargs, key):
    case = load_case(PAPER)
    args = {"params": params_from_cases([case, case]), "y0": y0_from_cases([case, case]),
            "t_eval": np.linspace(0.0, 1.0, 3)} | kwargs
    with pytest.raises(ParameterError) as err:
        integrate_batch(**args)
    assert err.value.key == key
