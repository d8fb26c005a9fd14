"""Rotor torque and beam damping: the balance laws read from integrated columns.

Tolerances: DOP853 keeps each step's local error below rtol |y| (atol is negligible here), so
after n accepted steps an invariant built from the state can have drifted by at most about
n rtol of its size (linear accumulation, the worst case for a non-chaotic flow). Quadrature
of the power on the output grid is checked by its own Richardson estimate (trapezoid on h
and 2h differ by 3/4 of the coarse error).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.integrate import solve_ivp

from dualspin import ParameterError, load_case
from dualspin.model import eom
from dualspin.model.batch import (
    params_from_cases,
    solve_batch,
    until_from_cases,
    y0_from_cases,
)
from dualspin.model.integrate import Integrator, integrate_state, time_grid, torque_segments
from dualspin.model.parameters import Case

PAPER = Path(__file__).parents[2] / "config" / "cases" / "paper_eq63.yaml"
RTOL, ATOL = 1e-10, 1e-12
T_END, DT, UNTIL = 10.0, 0.002, 6.0


@pytest.fixture(scope="module")
def maneuver():
    """Paper craft, strongly damped beam, rotor torque 5 N m for 6 s of 10."""
    case = replace(load_case(PAPER), c_y=3.0, rotor_torque=5.0, torque_until=UNTIL)
    t = time_grid(T_END, DT)
    res = solve_batch(params_from_cases([case]), y0_from_cases([case]), t, RTOL, ATOL,
                      until=until_from_cases([case]))
    assert res.ok.all()
    return case, t, res.y[0], int(res.n_steps[0])


@pytest.mark.slow  # compiles the batch integrator (numba)
def test_angular_momentum_magnitude_is_constant(maneuver):
    case, _, y, n = maneuver
    h = np.linalg.norm(eom.angular_momentum(y, eom.Params.of(case)), axis=0)
    assert np.max(np.abs(h - h[0])) / h[0] <= n * RTOL


def _work(t, y, p):
    """(trapezoid on h, Richardson error estimate) of the integral of dE/dt."""
    w = eom.power(y, p)
    fine = np.trapezoid(w, t)
    coarse = np.trapezoid(w[::2], t[::2])
    return fine, abs(fine - coarse) / 3.0


@pytest.mark.slow  # compiles the batch integrator (numba)
def test_energy_changes_by_the_work_of_torque_and_damping(maneuver):
    case, t, y, n = maneuver
    p = eom.Params.of(case)
    energy = eom.energy(y, p)
    k = int(round(UNTIL / DT))  # the torque stops at a grid point
    w1, e1 = _work(t[: k + 1], y[:, : k + 1], p)
    w2, e2 = _work(t[k:], y[:, k:], p.torque_off())
    dissipated = np.trapezoid(p.c_y * y[5] ** 2, t)
    assert dissipated > 1e-3 * abs(w1)  # the damping term is really exercised
    scale = np.max(np.abs(energy))
    assert abs(energy[-1] - energy[0] - (w1 + w2)) <= 4 * (e1 + e2) + n * RTOL * scale
    # without the damping term the balance fails by far more than that
    assert abs(energy[-1] - energy[0] - (w1 + w2 + dissipated)) > 100 * (
        4 * (e1 + e2) + n * RTOL * scale)


@pytest.mark.slow  # compiles the batch integrator (numba)
def test_rotor_momentum_grows_at_the_torque(maneuver):
    case, t, y, n = maneuver
    h_a = eom.rotor_momentum(y, eom.Params.of(case))
    expected = h_a[0] + case.rotor_torque * np.minimum(t, UNTIL)
    assert np.max(np.abs(h_a - expected)) <= n * RTOL * np.max(np.abs(h_a))
    assert h_a[-1] - h_a[0] == pytest.approx(case.rotor_torque * UNTIL, rel=1e-8)


@pytest.mark.slow  # compiles the batch integrator (numba)
def test_batch_and_scipy_take_the_same_segments(maneuver):
    """Both integrate [0, until] and [until, t_end] with the same DOP853 steps."""
    case, t, y, _ = maneuver
    ref = integrate_state(case, t, Integrator("DOP853", RTOL, ATOL))
    assert np.max(np.abs(ref - y) / (1.0 + np.abs(ref))) < 1e-9
    # a switch between grid points is handled the same way
    off_grid = replace(case, torque_until=UNTIL + DT / 3)
    ref = integrate_state(off_grid, t, Integrator("DOP853", RTOL, ATOL))
    res = solve_batch(params_from_cases([off_grid]), y0_from_cases([off_grid]), t, RTOL, ATOL,
                      until=until_from_cases([off_grid]))
    assert np.max(np.abs(ref - res.y[0]) / (1.0 + np.abs(ref))) < 1e-9
    # and a single continued integration through the switch is a different computation
    p = eom.Params.of(case)
    sol = solve_ivp(eom.rhs, (0.0, T_END), eom.initial_state(case), method="DOP853",
                    t_eval=t, rtol=RTOL, atol=ATOL, args=(p,))
    assert np.max(np.abs(sol.y[3] - y[3])) > 0.5 * case.rotor_torque / case.I_r * (T_END - UNTIL)


def test_segments_split_at_the_switch():
    case = replace(load_case(PAPER), rotor_torque=2.0, torque_until=0.25)
    t = np.linspace(0.0, 1.0, 5)
    (p1, t1), (p2, t2) = torque_segments(case, t)
    assert (p1.T, p2.T) == (2.0, 0.0)
    assert list(t1) == [0.0, 0.25] and list(t2) == [0.25, 0.5, 0.75, 1.0]
    [(p, tt)] = torque_segments(replace(case, torque_until=math.inf), t)
    assert p.T == 2.0 and tt is t


def _case_dict(**changes):
    data = yaml.safe_load(PAPER.read_text())
    data.update(changes)
    return data


def test_case_keys_for_torque_and_damping():
    data = _case_dict(rotor_torque={"value": 5.0, "until": 300.0})
    data["spacecraft"]["c_y"] = 0.5
    case = Case.from_dict(data)
    assert (case.rotor_torque, case.torque_until, case.c_y) == (5.0, 300.0, 0.5)
    assert Case.from_dict(case.to_dict()) == case
    plain = Case.from_dict(_case_dict(rotor_torque=5.0))
    assert (plain.rotor_torque, plain.torque_until, plain.c_y) == (5.0, math.inf, 0.0)
    assert Case.from_dict(plain.to_dict()) == plain


@pytest.mark.parametrize(
    ("torque", "c_y", "key"),
    [
        ({"value": 5.0, "until": -1.0}, 0.0, "rotor_torque.until"),
        ({"until": 3.0}, 0.0, "rotor_torque.value"),
        ({"value": 5.0, "stop": 3.0}, 0.0, "rotor_torque.stop"),
        ("fast", 0.0, "rotor_torque"),
        (0.0, -0.1, "spacecraft.c_y"),
    ],
)
def test_bad_torque_or_damping_names_the_key(torque, c_y, key):
    data = _case_dict(rotor_torque=torque)
    data["spacecraft"]["c_y"] = c_y
    with pytest.raises(ParameterError) as err:
        Case.from_dict(data)
    assert err.value.key == key
