"""Pointing accuracy: invariants of the attitude, nutation angle, closed forms."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from dualspin import ParameterError, load_case
from dualspin.analysis import pointing as pt
from dualspin.model.integrate import Integrator, simulate
from dualspin.model.scaling import barred_initial, to_barred

CASES = Path(__file__).resolve().parents[2] / "config" / "cases"
TIGHT = Integrator(rtol=1e-11, atol=1e-13)


@pytest.fixture(scope="module")
def case():
    return load_case(CASES / "paper_eq63.yaml")


@pytest.fixture(scope="module")
def traj(case):
    return simulate(case, 60.0, 0.05, TIGHT, attitude=True)


@pytest.fixture(scope="module")
def rigid():
    """Rigid limit: a vanishing tip (Ix = Iy = Iz = 1e-9, so D = 0 and the tip's reaction on
    the platform is ~1e-12 relative) on a soft beam (natural frequency 5 rad/s, not stiff),
    started undeflected. The platform then moves as the rigid axisymmetric dual-spinner."""
    paper = load_case(CASES / "paper_eq63.yaml")
    c = replace(paper, Ix=1e-9, Iy=1e-9, Iz=1e-9, K_y=25e-9, alpha0=0.0, alpha_dot0=0.0)
    return c, simulate(c, 60.0, 0.05, TIGHT, attitude=True)


def test_inertial_angular_momentum_is_constant(case, traj):
    # torque free: R(q) H_body is fixed. This also checks the quaternion kinematics
    # q' = q (x) (omega, 0) / 2 of eom.rhs_core (the other product order drifts by 2.5 %).
    H = pt.angular_momentum_inertial(traj, case)
    norm0 = np.linalg.norm(H[:, 0])
    assert np.max(np.abs(np.linalg.norm(H, axis=0) / norm0 - 1.0)) < 1e-11
    assert np.max(np.linalg.norm(H - H[:, :1], axis=0)) / norm0 < 1e-11
    # q starts at identity, so H_inertial(0) = H_body(0)
    np.testing.assert_allclose(H[:, 0], pt.angular_momentum_body(traj, case)[:, 0], rtol=1e-15)


def test_nutation_from_quaternion_equals_body_axes(case, traj):
    H_body = pt.angular_momentum_body(traj, case)
    H0 = pt.angular_momentum_inertial(traj, case)[:, 0]
    theta = pt.nutation_angle(H_body)
    # the flexible tip modulates the nutation around its rigid value (0.288..0.410 deg)
    assert 0.25 < np.degrees(theta.min()) < np.degrees(pt.rigid_nutation_angle(case))
    assert np.degrees(theta.max()) < 0.45
    assert np.max(np.abs(pt.nutation_from_quaternion(traj, H0) - theta)) < 1e-9


def test_rigid_limit_matches_closed_form(rigid):
    c, df = rigid
    theta = pt.nutation_angle(pt.angular_momentum_body(df, c))
    wx, wy, wz = c.omega0
    closed = np.arctan(c.A * np.hypot(wx, wy) / (c.C * wz + c.I_r * (c.omega_s0 + wz)))
    assert pt.rigid_nutation_angle(c) == pytest.approx(closed, rel=1e-15)
    assert np.max(np.abs(theta - closed)) < 1e-9
    H0 = pt.angular_momentum_inertial(df, c)[:, 0]
    assert np.max(np.abs(pt.nutation_from_quaternion(df, H0) - closed)) < 1e-9


def test_nutation_from_barred_round_trip(case, traj):
    cols = ["omega_x", "omega_y", "omega_z", "omega_s", "alpha", "alpha_dot"]
    _, yb = to_barred(case, traj["t"], traj[cols].to_numpy().T)
    theta = pt.nutation_from_barred(case, yb[0], yb[1], yb[2], yb[4], yb[5])
    ref = pt.nutation_angle(pt.angular_momentum_body(traj, case))
    assert np.max(np.abs(theta - ref)) < 1e-13


def test_nutation_from_barred_unperturbed_is_rigid_closed_form(case):
    # Eqs 22-25 with e = 0: omega_bar = (a cos xi, a sin xi, b), alpha = 0 -> constant theta
    b0 = barred_initial(case)
    xi = np.linspace(0.0, 2 * np.pi, 7)
    theta = pt.nutation_from_barred(case, b0.wx * np.cos(xi), b0.wx * np.sin(xi), b0.wz,
                                    0.0, 0.0)
    np.testing.assert_allclose(theta, pt.rigid_nutation_angle(case), rtol=1e-13)


@pytest.mark.parametrize("b", [(1, 0, 0), (0, 1, 0), (1, 1, 1), (0, 1, 0.1), (0, 0, -1)])
def test_pointing_error_bounded_by_nutation(case, traj, b):
    H = pt.angular_momentum_body(traj, case)
    theta = pt.nutation_angle(H)
    delta = pt.pointing_error(H, b)
    assert np.all(np.abs(delta) <= theta + 1e-12)  # spherical triangle inequality
    assert np.max(np.abs(delta)) > 0.5 * theta.min()  # and it is of the nutation's size


def test_pointing_error_special_boresights(case, traj):
    H = pt.angular_momentum_body(traj, case)
    theta = pt.nutation_angle(H)
    np.testing.assert_allclose(pt.pointing_error(H, (0, 0, 2.0)), theta, atol=1e-15)
    # along x: angle(x, H) - 90 deg = -asin(H_x / |H|)
    x_err = -np.arcsin(H[0] / np.linalg.norm(H, axis=0))
    np.testing.assert_allclose(pt.pointing_error(H), x_err, atol=1e-15)


def test_add_pointing_columns(case, traj):
    out = pt.add_pointing_columns(traj, case, boresight=(0, 1, 0))
    assert "nutation_deg" not in traj.columns
    H = pt.angular_momentum_body(traj, case)
    np.testing.assert_allclose(out["nutation_deg"], np.degrees(pt.nutation_angle(H)), rtol=1e-15)
    np.testing.assert_allclose(out["pointing_deg"], np.degrees(pt.pointing_error(H, (0, 1, 0))),
                               rtol=1e-15)
    np.testing.assert_array_equal(out["omega_x"], traj["omega_x"])


def test_bad_inputs(case, traj):
    H = pt.angular_momentum_body(traj, case)
    with pytest.raises(ParameterError, match="boresight"):
        pt.pointing_error(H, (0, 0, 0))
    with pytest.raises(ParameterError, match="boresight"):
        pt.pointing_error(H, (1, np.nan, 0))
    with pytest.raises(ParameterError, match="q_w"):
        pt.angular_momentum_inertial(traj.drop(columns="q_w"), case)
    with pytest.raises(ParameterError, match="rotor_torque"):
        pt.nutation_from_barred(replace(case, rotor_torque=1.0), 0.5, 0.0, 0.9, 0.1, 0.0)
