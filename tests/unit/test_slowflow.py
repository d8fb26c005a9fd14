"""The averaged slow flow against the full equations (spin-up torques, damping values)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from dualspin import ParameterError, load_case
from dualspin.analysis import slowflow as sf
from dualspin.model import eom
from dualspin.model.batch import params_from_cases, solve_batch, until_from_cases, y0_from_cases

PAPER = Path(__file__).parents[2] / "config" / "cases" / "paper_eq63.yaml"
THETA = math.radians(0.3)
# The averages are exact for the linearised mode; what they neglect is of relative size
# theta^2 ~ 3e-5 (quartic terms) and of the torque's change of h_a per nutation period,
# T / (h_a lambda) < 3e-4 here; 1e-3 bounds both with a margin of 3.
AVERAGING_TOL = 1e-3


def _full(case, t):
    res = solve_batch(params_from_cases([case]), y0_from_cases([case]), t,
                      until=until_from_cases([case]))
    assert res.ok.all()
    return res.y[0]


def _damping(case, zeta):
    """c_y for the damping ratio zeta of the bare torsion oscillator, c_y / (2 sqrt(K_y Iy))."""
    return zeta * 2.0 * math.sqrt(case.K_y * case.Iy)


def _steady(case):
    p = eom.Params.of(case)
    y0 = eom.initial_state(case)
    return p, sf.SteadySpin(float(np.linalg.norm(eom.angular_momentum(y0, p))),
                            float(eom.rotor_momentum(y0, p)))


@pytest.fixture(scope="module")
def paper():
    return load_case(PAPER)


def _counter_spinning(case):
    """The paper's craft with the platform at 5 rad/s and the rotor spinning against it:
    H = 0.4 A omega_z, so the platform spins faster than H/A."""
    wz = 5.0
    H = 0.4 * case.A * wz
    return replace(case, omega0=(0.0, 0.0, wz), omega_s0=(H - case.C * wz) / case.I_r - wz)


def _steady_state(spin, p):
    W = spin.omega_0(p)
    return np.array([0.0, 0.0, W, spin.h_a / p.I_r - W, 0.0, 0.0])


def test_linear_matrix_is_the_jacobian_of_the_full_equations(paper):
    """Central differences, step 1e-6: truncation ~1e-12, round-off ~1e-10 of the entries."""
    p, spin = _steady(replace(paper, c_y=3.0))
    y = _steady_state(spin, p)
    rows = [0, 1, 4, 5]
    J = np.empty((4, 4))
    for j, k in enumerate(rows):
        d = np.zeros(6)
        d[k] = 1e-6
        J[:, j] = (eom.rhs(0.0, y + d, p)[rows] - eom.rhs(0.0, y - d, p)[rows]) / 2e-6
    G = sf.linear_matrix(p, spin)
    assert np.max(np.abs(G - J)) <= 1e-8 * np.max(np.abs(G))
    assert np.max(np.abs(sf.linear_matrix(p._replace(c_y=0.0), spin) - J)) > 1e-3


def test_nutation_energy_form_is_the_hessian_of_the_exact_one(paper):
    """Q against second differences (step 1e-4) of the exact E - E_0(|H|, h_a); round-off
    ~ 1e-16 E / h^2 ~ 3e-3 on entries of size A = 600."""
    p, spin = _steady(paper)
    y = _steady_state(spin, p)
    rows, h = [0, 1, 4, 5], 1e-4

    def f(x):
        z = y.copy()
        z[rows] += x
        return float(sf.nutation_energy(z, p))

    Q = np.empty((4, 4))
    for i in range(4):
        for j in range(4):
            ei, ej = np.eye(4)[i] * h, np.eye(4)[j] * h
            Q[i, j] = (f(ei + ej) - f(ei - ej) - f(ej - ei) + f(-ei - ej)) / (4 * h * h)
    forms = sf.quadratic_forms(p, spin)
    assert np.max(np.abs(forms["Q"] - Q)) <= 1e-5 * np.max(np.abs(Q))


@pytest.mark.parametrize("torque", [20.0, 50.0])
@pytest.mark.slow  # compiles the batch integrator (numba)
def test_spin_up_nutation_energy_and_angle_match_the_full_equations(paper, torque):
    dh = 1000.0  # N m s added to the rotor
    case = sf.mode_state(replace(paper, rotor_torque=torque, torque_until=dh / torque), THETA)
    t = np.linspace(0.0, case.torque_until + 10.0, 2001)
    y = _full(case, t)
    p = eom.Params.of(case)
    en = sf.nutation_energy(y, p)
    slow = sf.slow_flow(case, t)
    assert slow.h_a.iloc[-1] == pytest.approx(float(eom.rotor_momentum(y[:, -1], p)), rel=1e-9)
    err = np.max(np.abs(slow.nutation_energy.to_numpy() / en - 1.0))
    assert err < AVERAGING_TOL
    assert abs(en[-1] / en[0] - 1.0) > 30 * AVERAGING_TOL  # a frozen E_n would fail
    H = eom.angular_momentum(y, p)
    after = t > case.torque_until
    theta = math.sqrt(np.mean(H[0, after] ** 2 + H[1, after] ** 2)) / np.linalg.norm(H[:, 0])
    assert slow.theta_rms.iloc[-1] == pytest.approx(theta, rel=AVERAGING_TOL)


@pytest.mark.parametrize("zeta", [0.005, 0.01])
@pytest.mark.parametrize(("craft", "sign"), [("paper", 1.0), ("counter", -1.0)])
@pytest.mark.slow  # compiles the batch integrator (numba)
def test_damping_rate_and_sign_match_the_full_equations(paper, zeta, craft, sign):
    """Decay for the paper's craft (platform slower than H/A), growth when faster."""
    base = paper if craft == "paper" else _counter_spinning(paper)
    case = sf.mode_state(replace(base, c_y=_damping(base, zeta)), THETA)
    p, spin = _steady(case)
    mode = sf.nutation_mode(p, spin)
    assert mode.sign == sign
    assert (spin.omega_0(p) < spin.H / p.A) == (sign > 0)
    predicted = sf.rate(p, spin, 0.0)
    t = np.linspace(0.0, 0.3 / abs(predicted), 1001)
    en = sf.nutation_energy(_full(case, t), p)
    assert np.all(np.sign(en) == sign)
    measured = np.polyfit(t, np.log(np.abs(en)), 1)[0]
    assert measured * sign < 0  # |E_n| decays with E_n > 0, grows with E_n < 0
    assert measured == pytest.approx(predicted, rel=AVERAGING_TOL)
    slow = sf.slow_flow(case, t)
    assert slow.nutation_energy.iloc[-1] == pytest.approx(en[-1], rel=AVERAGING_TOL)


@pytest.mark.slow  # compiles the batch integrator (numba)
def test_mode_state_has_the_requested_nutation(paper):
    """The full equations started on the mode follow it: the rms nutation angle asked for,
    and alpha(t) = Re(a v_alpha e^{i lambda t}) (any free torsion would show as a beat)."""
    case = sf.mode_state(paper, THETA)
    p, spin = _steady(case)
    t = np.linspace(0.0, 20.0, 4001)
    y = _full(case, t)
    H = eom.angular_momentum(y, p)
    theta = math.sqrt(np.mean(H[0] ** 2 + H[1] ** 2)) / spin.H
    assert theta == pytest.approx(THETA, rel=1e-3)
    mode = sf.nutation_mode(p, spin)
    v = mode.vector * (case.omega0[0] / mode.vector[0])
    alpha = np.real(v[2] * np.exp(1j * mode.frequency * t))
    assert np.max(np.abs(y[4] - alpha)) < 1e-2 * np.max(np.abs(alpha))
    free = sf.mode_state(replace(paper, alpha0=0.0), THETA)
    assert free.alpha0 == pytest.approx(case.alpha0, rel=1e-4)  # the mode, not its own alpha0


def test_bad_times_are_a_parameter_error(paper):
    with pytest.raises(ParameterError) as err:
        sf.slow_flow(paper, [0.0, 2.0, 1.0])
    assert err.value.key == "t"
