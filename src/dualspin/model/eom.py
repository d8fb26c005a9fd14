"""Full dimensional equations of motion (Eqs 7-11 as derived from the Lagrangian, Eq 4 + Eq 6).

State ``y = (omega_x, omega_y, omega_z, omega_s, alpha, alpha_dot)`` in platform axes, with
``omega_s`` the rotor rate relative to the platform. With D = Ix - Iz, s = sin(alpha),
c = cos(alpha) the system angular momentum about the mass centre is (platform axes)

    H = J(alpha) omega + I_r (omega_s + omega_z) k + Iy alpha_dot j,
    J = [[A - D s^2, 0, -D s c], [0, A, 0], [-D s c, 0, C + D s^2]],

and Lagrange's equations for the quasi-coordinates omega, the rotor angle and alpha are

    dH/dt + omega x H = 0                                           (Eqs 7-9)
    I_r (omega_s' + omega_z') = T~                                  (Eq 10)
    Iy (alpha'' + omega_y') + K_y alpha + D (wx c - wz s)(wx s + wz c) = -c_y alpha'   (Eq 11)

with the beam's torsional damping -c_y alpha' as generalised force on alpha (beyond the paper,
which has c_y = 0): dE/dt = T~ omega_s - c_y alpha'^2 while H stays constant in inertial
space. Together,
i.e. M(q) qdd = f(q, qd, T~) with qdd = (omega_x', omega_y', omega_z', omega_s', alpha'').
The printed Eqs 8 and 9 differ from this in three terms (see ``results/derivation``).
:mod:`dualspin.audit.derivation` derives the same equations symbolically; the tests tie both.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from dualspin.model.parameters import Case


class Params(NamedTuple):
    """Numbers the right-hand side needs, in SI units."""

    A: float
    C: float
    I_r: float
    K_y: float
    Ix: float
    Iy: float
    Iz: float
    T: float  # rotor torque T~ of Eq 10
    c_y: float = 0.0  # torsional damping of the beam [N m s/rad], generalised force -c_y alpha'

    @classmethod
    def of(cls, case: Case) -> Params:
        """The case's numbers while its rotor torque acts (t < ``case.torque_until``)."""
        return cls(case.A, case.C, case.I_r, case.K_y, case.Ix, case.Iy, case.Iz,
                   case.rotor_torque, case.c_y)

    def torque_off(self) -> Params:
        """The same craft after its rotor torque has been switched off."""
        return self._replace(T=0.0)


def initial_state(case: Case) -> np.ndarray:
    """(omega_x, omega_y, omega_z, omega_s, alpha, alpha_dot) at t = 0."""
    return np.array([*case.omega0, case.omega_s0, case.alpha0, case.alpha_dot0], dtype=float)


def inertia_momentum(wx, wy, wz, ws, ad, s, c, A, C, Ir, Iy, D):
    """J(alpha) entries (Jxx, Jzz, Jxz) and H = J omega + I_r (omega_s + omega_z) k +
    Iy alpha_dot j (Eqs 4, 7-9; module docstring) from s = sin alpha, c = cos alpha and
    D = Ix - Iz. Floats or broadcasting arrays alike; compiled as is by :mod:`.batch`."""
    jxx = A - D * s * s
    jzz = C + D * s * s
    jxz = -D * s * c
    hx = jxx * wx + jxz * wz
    hy = A * wy + Iy * ad
    hz = jxz * wx + jzz * wz + Ir * (ws + wz)
    return jxx, jzz, jxz, hx, hy, hz


def mass_matrix(y, p: Params) -> np.ndarray:
    """M(q) of M qdd = f, rows (x, y, z, rotor, alpha), columns (wx', wy', wz', ws', alpha'')."""
    jxx, jzz, jxz, *_ = inertia_momentum(*y[:4], y[5], math.sin(y[4]), math.cos(y[4]),
                                         p.A, p.C, p.I_r, p.Iy, p.Ix - p.Iz)
    return np.array(
        [
            [jxx, 0.0, jxz, 0.0, 0.0],
            [0.0, p.A, 0.0, 0.0, p.Iy],
            [jxz, 0.0, jzz + p.I_r, p.I_r, 0.0],
            [0.0, 0.0, p.I_r, p.I_r, 0.0],
            [0.0, p.Iy, 0.0, 0.0, p.Iy],
        ]
    )


def forcing(y, p: Params) -> np.ndarray:
    """f(q, qd, T~) of M qdd = f (same row order as :func:`mass_matrix`)."""
    wx, wy, wz, ws, a, ad = (float(v) for v in y[:6])
    D = p.Ix - p.Iz
    s, c = math.sin(a), math.cos(a)
    s2, c2 = 2.0 * s * c, c * c - s * s
    jxx, jzz, jxz, hx, hy, hz = inertia_momentum(wx, wy, wz, ws, ad, s, c,
                                                 p.A, p.C, p.I_r, p.Iy, D)
    # (dJ/dt) omega, with dJ/dalpha = D [[-sin2a, 0, -cos2a], [0, 0, 0], [-cos2a, 0, sin2a]]
    jdot_x = ad * D * (-s2 * wx - c2 * wz)
    jdot_z = ad * D * (-c2 * wx + s2 * wz)
    return np.array(
        [
            -jdot_x - (wy * hz - wz * hy),
            -(wz * hx - wx * hz),
            -jdot_z - (wx * hy - wy * hx),
            p.T,
            -p.K_y * a - D * (wx * c - wz * s) * (wx * s + wz * c) - p.c_y * ad,
        ]
    )


def rhs_core(y, A, C, Ir, Ky, Ix, Iy, Iz, T, cy, out):
    """Closed-form solution of M qdd = f written into ``out`` (plain floats; numba-able).

    ``y`` may carry a quaternion (x, y, z, w; platform -> inertial) in y[6:10]; its
    kinematics q' = q (x) (omega, 0) / 2 are then filled in too.
    """
    wx, wy, wz, ws, a, ad = y[0], y[1], y[2], y[3], y[4], y[5]
    D = Ix - Iz
    s = math.sin(a)
    c = math.cos(a)
    s2 = 2.0 * s * c
    c2 = c * c - s * s
    jxx, jzz, jxz, hx, hy, hz = inertia_momentum(wx, wy, wz, ws, ad, s, c, A, C, Ir, Iy, D)
    fx = -ad * D * (-s2 * wx - c2 * wz) - (wy * hz - wz * hy)
    fy = -(wz * hx - wx * hz)
    fz = -ad * D * (-c2 * wx + s2 * wz) - (wx * hy - wy * hx) - T
    fa = -Ky * a - D * (wx * c - wz * s) * (wx * s + wz * c) - cy * ad
    det = jxx * jzz - jxz * jxz
    dwx = (jzz * fx - jxz * fz) / det
    dwz = (jxx * fz - jxz * fx) / det
    dwy = (fy - fa) / (A - Iy)
    out[0] = dwx
    out[1] = dwy
    out[2] = dwz
    out[3] = T / Ir - dwz
    out[4] = ad
    out[5] = fa / Iy - dwy
    if y.shape[0] >= 10:
        qx, qy, qz, qw = y[6], y[7], y[8], y[9]
        out[6] = 0.5 * (qw * wx + qy * wz - qz * wy)
        out[7] = 0.5 * (qw * wy + qz * wx - qx * wz)
        out[8] = 0.5 * (qw * wz + qx * wy - qy * wx)
        out[9] = -0.5 * (qx * wx + qy * wy + qz * wz)


def rhs(t, y, p: Params):
    """dy/dt of the full equations (plain Python; the baseline right-hand side)."""
    out = np.empty_like(y, dtype=float)
    rhs_core(y, *p, out)
    return out


def angular_momentum(y, p: Params) -> np.ndarray:
    """System angular momentum H in platform axes, (3, ...) broadcast over states (3, N)."""
    wx, wy, wz, ws, a, ad = (np.asarray(y[i], dtype=float) for i in range(6))
    *_, hx, hy, hz = inertia_momentum(wx, wy, wz, ws, ad, np.sin(a), np.cos(a),
                                      p.A, p.C, p.I_r, p.Iy, p.Ix - p.Iz)
    return np.stack([hx, hy, hz])


def energy(y, p: Params):
    """Total mechanical energy T + V (Eq 4 + Eq 6) [J], broadcast over states (6, N)."""
    wx, wy, wz, ws, a, ad = (np.asarray(y[i], dtype=float) for i in range(6))
    jxx, jzz, jxz, *_ = inertia_momentum(wx, wy, wz, ws, ad, np.sin(a), np.cos(a),
                                         p.A, p.C, p.I_r, p.Iy, p.Ix - p.Iz)
    kin = 0.5 * (jxx * wx**2 + 2 * jxz * wx * wz + jzz * wz**2 + p.A * wy**2)
    kin = kin + 0.5 * p.I_r * (ws + wz) ** 2 + p.Iy * wy * ad + 0.5 * p.Iy * ad**2
    return kin + 0.5 * p.K_y * a**2


def power(y, p: Params):
    """dE/dt = T~ omega_s - c_y alpha'^2 [W]: the work rate of the non-conservative forces."""
    return p.T * np.asarray(y[3], dtype=float) - p.c_y * np.asarray(y[5], dtype=float) ** 2


def rotor_momentum(y, p: Params):
    """The rotor's axial angular momentum h_a = I_r (omega_s + omega_z) [N m s] (Eq 10)."""
    return p.I_r * (np.asarray(y[3], dtype=float) + np.asarray(y[2], dtype=float))


def quat_rotate(q, v):
    """Rotate platform-axis vectors v (3, N) into inertial axes by quaternions q (4, N) xyzw."""
    qv = np.asarray(q[:3], dtype=float)
    qw = np.asarray(q[3], dtype=float)
    v = np.asarray(v, dtype=float)
    t = 2.0 * np.cross(qv, v, axis=0)
    return v + qw * t + np.cross(qv, t, axis=0)
